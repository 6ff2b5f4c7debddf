"""What the per-pixel accuracy scripts read from `skelgi compare --pixels --json`."""

FACTOR_KEYS = ("median_factor", "p90_factor")


def factor(value):
    """A factor error as compare prints it: a number, or "inf" where an estimate is 0."""
    return float("inf") if value == "inf" else float(value)
