"""The statistics the study scripts share: a mean and its 95% margin (Student's t)."""
import math

# Two-sided 97.5% quantiles of Student's t by degrees of freedom (the next tabulated one
# at or above dof; 1.960 beyond 120).
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 10: 2.228, 20: 2.086, 30: 2.042,
        60: 2.000, 120: 1.980}


def t975(dof):
    for k in sorted(T975):
        if dof <= k:
            return T975[k]
    return 1.960


def mean_ci(d):
    """The mean of d and its 95% margin; (nan, nan) for no values, a margin of 0 for one."""
    n = len(d)
    if n == 0:
        return float("nan"), float("nan")
    m = sum(d) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1)) if n > 1 else 0.0
    return m, t975(n - 1) * sd / math.sqrt(n)
