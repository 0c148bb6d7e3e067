"""Breaking a label's text into lines that fit a width, for any measure of text width."""


def fit_lines(text, width, measure):
    """``text`` broken at spaces into lines no wider than ``width`` by ``measure``;
    a word wider than the line alone is cut at characters."""
    lines = []
    for paragraph in text.split("\n"):
        line = ""
        for word in paragraph.split(" "):
            candidate = word if not line else f"{line} {word}"
            if measure(candidate) <= width or not line:
                line = candidate
            else:
                lines.append(line)
                line = word
            while measure(line) > width and len(line) > 1:
                cut = _longest_prefix(line, width, measure)
                lines.append(line[:cut])
                line = line[cut:]
        lines.append(line)
    return lines


def _longest_prefix(text, width, measure):
    lo, hi = 1, len(text)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if measure(text[:mid]) <= width:
            lo = mid
        else:
            hi = mid - 1
    return max(lo, 1)
