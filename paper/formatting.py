"""How the report prints numbers: significant digits, intervals, percentages."""
import math

#: What the report prints for a number that is not available.
NOT_AVAILABLE = "n/a"


def number(value, digits=3):
    """A number as the book prints it: ``digits`` significant digits, n/a for None or NaN."""
    if value is None or not math.isfinite(value):
        return NOT_AVAILABLE
    if float(value).is_integer() and abs(value) < 1e6:
        return str(int(value))
    text = f"{value:.{digits}g}"
    if "e" in text:  # 1.5e-05 -> 1.5e-5
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def interval(pair, digits=3):
    """An interval as the book prints it, "[low, high]"."""
    if pair is None:
        return NOT_AVAILABLE
    return f"[{number(pair[0], digits)}, {number(pair[1], digits)}]"


def percent(value):
    """A fraction as a percentage, "12 %"."""
    return NOT_AVAILABLE if value is None or not math.isfinite(value) else f"{100 * value:.0f} %"
