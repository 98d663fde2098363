"""Numbers as text (analysis.number_format): the one writer of the report's, the causes' and the study's numbers."""
import math

import numpy as np

from analysis.number_format import fmt_duration, fmt_number, fmt_pm, fmt_pm_each


def test_a_number_that_is_not_one_reads_n_a():
    assert fmt_number(None) == fmt_number(math.nan) == fmt_number(np.inf) == "n/a"
    assert fmt_pm(math.nan, 0.1) == "n/a" and fmt_duration(math.nan) == "n/a"
    assert fmt_pm_each(math.nan, 0.1) == "n/a ± 0.1"


def test_significant_figures_and_the_se():
    assert fmt_number(0.0123456) == "0.0123" and fmt_number(13952.0, 5) == "13952"
    assert fmt_pm(0.31234, 0.012345) == "0.312 ± 0.012" and fmt_pm(0.31234, math.nan) == "0.312 (SE n/a)"
    assert fmt_pm_each(0.01234, 0.005678, 2) == "0.012 ± 0.0057"


def test_durations_in_seconds_minutes_and_hours():
    assert fmt_duration(59.94) == "59.9 s" and fmt_duration(60) == "1 min 00 s"
    assert fmt_duration(1598.3) == "26 min 38 s" and fmt_duration(7300) == "2 h 01 min"
