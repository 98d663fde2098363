"""The workflow's one error type: a bad config, named by key, value and allowed range."""
from __future__ import annotations

STRING_NUMBER_HINT = (" (a string: YAML reads 1e-3, and snakemake --config reads every value, as a string;"
                      " write 1.0e-3 in a config file)")


class ConfigError(ValueError):
    """Invalid workflow config; the message names the key, the value and the allowed range."""
