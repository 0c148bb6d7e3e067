"""Breaking a label's text into lines that fit a width, for any measure of text width, and the
part of a message that fits Blender's status bar."""

STATUS_CHARS = 96  # what the status bar shows of a report in a 1280-pixel-wide window, with room to spare
REPORT_CHARS = 150  # a line of Blender's report popup that a 1280-pixel-wide window shows whole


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


def status_line(message, limit=STATUS_CHARS):
    """A message short enough for the status bar: the message itself when it fits, else its first
    sentence, else its first words; a shortened one says where the whole text is."""
    if len(message) <= limit:
        return message
    more = " (details: Info editor)"
    first = message.split(". ")[0].rstrip(".")
    if len(first) + len(more) <= limit:
        return first + more
    words = ""
    for word in message.split(" "):
        if len(words) + len(word) + 1 + len(more) + 1 > limit:
            break
        words = f"{words} {word}" if words else word
    return (words or message[:limit - len(more) - 1]) + "\u2026" + more


def report_lines(message, limit=REPORT_CHARS):
    """``message`` in lines for Blender's report popup, which gives each line of a report a label and
    cuts a line wider than the window: its own lines, each broken after whole sentences where it is
    longer than ``limit``. A sentence is never broken (a file path in it stays whole and searchable)."""
    lines = []
    for paragraph in message.split("\n"):
        sentences = [s + "." for s in paragraph.split(". ")]
        sentences[-1] = sentences[-1][:-1]  # the paragraph's own end
        line = ""
        for sentence in sentences:
            candidate = f"{line} {sentence}" if line else sentence
            if len(candidate) <= limit or not line:
                line = candidate
            else:
                lines.append(line)
                line = sentence
        lines.append(line)
    return lines
