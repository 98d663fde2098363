#!/bin/bash
# ringshear CI: a single-node SLURM (adapted from ../shared/cluster/, checked on Debian 12, 2 cores). Stop: .ci/slurm-down.sh
# Single-node SLURM for CI on Debian 12 (slurm 22.05), no systemd. Run as root.
# WITH_DBD=1 also sets up slurmdbd + local MariaDB so that `sacct` works.
set -euo pipefail
WITH_DBD=${WITH_DBD:-0}
export DEBIAN_FRONTEND=noninteractive
PKGS="slurmctld slurmd slurm-client munge"
[ "$WITH_DBD" = 1 ] && PKGS="$PKGS slurmdbd mariadb-server"
# install what is missing (nothing to fetch, and no network needed, once they are installed)
MISSING=""
for p in $PKGS; do
  [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)" = "install ok installed" ] || MISSING="$MISSING $p"
done
if [ -n "$MISSING" ]; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends $MISSING >/dev/null
fi

# --- munge (postinst normally creates the key already)
[ -s /etc/munge/munge.key ] || dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
chown munge:munge /etc/munge/munge.key; chmod 0400 /etc/munge/munge.key
install -d -o munge -g munge -m 0755 /run/munge
runuser -u munge -- /usr/sbin/munged        # daemonizes; pid in /run/munge/munged.pid
munge -n | unmunge >/dev/null

# --- slurm.conf
HOST=$(hostname -s)
CPUS=$(nproc)
MEM=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p'); MEM=$((MEM * 95 / 100))
install -d -o slurm -g slurm /var/spool/slurmctld /var/log/slurm /run/slurm
install -d /var/spool/slurmd
if [ "$WITH_DBD" = 1 ]; then
  ACCT="AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost"
else
  ACCT="AccountingStorageType=accounting_storage/none"
fi
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=ci
SlurmctldHost=${HOST}
SlurmUser=slurm
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurm/slurmctld.pid
SlurmdPidFile=/run/slurm/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=500
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
MailProg=/bin/true
JobAcctGatherType=jobacct_gather/none
${ACCT}
JobCompType=jobcomp/filetxt
JobCompLoc=/var/log/slurm/jobcomp.log
MinJobAge=300
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
NodeName=${HOST} CPUs=${CPUS} RealMemory=${MEM} State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

# --- optional accounting: MariaDB + slurmdbd
if [ "$WITH_DBD" = 1 ]; then
  install -d -o mysql -g mysql /run/mysqld
  nohup mariadbd --user=mysql >/var/log/slurm/mariadbd.log 2>&1 &
  echo $! > /run/slurm/mariadbd.pid
  for i in $(seq 60); do mysqladmin ping >/dev/null 2>&1 && break; sleep 1; done
  mysql -e "CREATE DATABASE IF NOT EXISTS slurm_acct_db;
            CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY 'slurmpw';
            GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost';"
  cat > /etc/slurm/slurmdbd.conf <<CONF
AuthType=auth/munge
DbdHost=localhost
SlurmUser=slurm
PidFile=/run/slurm/slurmdbd.pid
LogFile=/var/log/slurm/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageUser=slurm
StoragePass=slurmpw
StorageLoc=slurm_acct_db
CONF
  chown slurm:slurm /etc/slurm/slurmdbd.conf; chmod 600 /etc/slurm/slurmdbd.conf
  /usr/sbin/slurmdbd
  for i in $(seq 30); do sacctmgr -n list cluster >/dev/null 2>&1 && break; sleep 1; done
  sacctmgr -i add cluster ci >/dev/null
fi

/usr/sbin/slurmctld      # daemonizes, drops to SlurmUser
/usr/sbin/slurmd         # daemonizes, runs as root
for i in $(seq 30); do [ "$(sinfo -h -o %T 2>/dev/null || true)" = idle ] && break; sleep 1; done
sinfo || true
if [ "$(sinfo -h -o %T 2>/dev/null || true)" != idle ]; then
  echo "slurm-up: the node is not idle after 30 s; the logs' ends:" >&2
  tail -n 20 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true
  exit 1
fi
# one job through the scheduler, and its job-completion record (JobCompType above; tests/workflow/test_cluster.py
# reads these records)
JOBCOMP=/var/log/slurm/jobcomp.log
jobcomp_lines() { if [ -f "$JOBCOMP" ]; then wc -l < "$JOBCOMP"; else echo 0; fi; }
BEFORE=$(jobcomp_lines)
timeout 60 srun -N1 hostname
for i in $(seq 10); do [ "$(jobcomp_lines)" -gt "$BEFORE" ] && break; sleep 1; done
[ "$(jobcomp_lines)" -gt "$BEFORE" ] || { echo "slurm-up: no job-completion record of srun in $JOBCOMP" >&2; exit 1; }
tail -n 1 "$JOBCOMP"
