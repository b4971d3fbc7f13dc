"""Validation problems with their source location, collected rather than raised one at a time.

Every problem prints as `FILE:LINE:COL: error: message (hint: ...)`, the format compilers and editors
understand, so a user can jump straight to the offending line.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Use:
    """Where a named subtree is used (`use: {tree: NAME}`); a location inside the instance carries it."""

    name: str
    loc: Location
    definition: Location

MAX_MESSAGE_CHARS = 400
"""Longest message or hint printed; longer ones keep their start and end (`shorten`)."""


def shorten(text: str, limit: int = 80) -> str:
    """`text` itself, or its start and end around "..." with the number of characters left out, so a
    1 MB key or value never floods a message."""
    if len(text) <= limit:
        return text
    tail = max(10, limit // 5)
    head = limit - tail - 20
    return f"{text[:head]}...[{len(text) - head - tail} characters]...{text[-tail:]}"


@dataclass(frozen=True)
class Location:
    """A position in a source file; line and column are 1-based. `via`: the subtree uses (outermost
    first) through which this position, written in a subtree definition, was reached."""

    file: str
    line: int = 1
    col: int = 1
    via: tuple[Use, ...] = field(default=(), compare=False, repr=False)

    def __init__(self, file: str, line: int = 1, col: int = 1, via: tuple[Use, ...] = ()) -> None:
        # The attributes written into the instance's dict, past the frozen dataclass's
        # `__setattr__` (four `object.__setattr__` calls): a tree file makes tens of thousands of
        # locations.
        attributes = self.__dict__
        attributes["file"] = file
        attributes["line"] = line
        attributes["col"] = col
        attributes["via"] = via

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"

    def plain(self) -> Location:
        """The position alone, without the uses that reached it."""
        return Location(self.file, self.line, self.col) if self.via else self


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a tree or object file."""

    loc: Location
    message: str
    hint: str = ""

    def __str__(self) -> str:
        text = f"{self.loc}: error: {self.message}"
        return f"{text} (hint: {self.hint})" if self.hint else text


class ValidationError(Exception):
    """Raised once, after loading, with every problem found."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = sorted(problems, key=lambda p: (p.loc.file, p.loc.line, p.loc.col, p.message))
        super().__init__("\n".join(str(p) for p in self.problems))


class Problems:
    """Collects problems while a file is checked; `raise_if_any` ends validation."""

    def __init__(self) -> None:
        self.items: list[Problem] = []

    def add(self, loc: Location, message: str, hint: str = "") -> None:
        """Add a problem; one found inside a subtree instance is reported at the definition and, once
        more, at every use that reached it."""
        if loc.via:
            inner = loc.via[-1]
            self._add(Problem(loc.plain(), f"{message} (in subtree '{inner.name}')", hint))
            for use in loc.via:
                self._add(Problem(use.loc.plain(), f"in subtree '{use.name}' (defined at "
                                  f"{_short(use.definition, use.loc)}): "
                                  f"{message} (at {_short(loc, use.loc)})", hint))
            return
        self._add(Problem(loc, message, hint))

    def _add(self, problem: Problem) -> None:
        loc = problem.loc
        if len(loc.file) > MAX_MESSAGE_CHARS:
            loc = Location(shorten(loc.file, MAX_MESSAGE_CHARS), loc.line, loc.col)
        problem = Problem(loc, shorten(problem.message, MAX_MESSAGE_CHARS),
                          shorten(problem.hint, MAX_MESSAGE_CHARS))
        if problem not in self.items:
            self.items.append(problem)

    def __bool__(self) -> bool:
        return bool(self.items)

    def raise_if_any(self) -> None:
        if self.items:
            raise ValidationError(self.items)


def _short(loc: Location, seen_from: Location) -> str:
    """`line 12:9` for a position in the same file as `seen_from`, else FILE:LINE:COL."""
    return f"line {loc.line}:{loc.col}" if loc.file == seen_from.file else str(loc.plain())


def did_you_mean(word: str, options, listed_by: str = "") -> str:
    """A hint naming the closest option ("did you mean 'selector'?") or listing the options; more than
    12 options are not listed when `listed_by` names a command that lists them (`hybridtree nodes`)."""
    import difflib

    options = sorted(str(o) for o in options)
    word = str(word)
    close = difflib.get_close_matches(word, options, n=1, cutoff=0.6) if len(word) <= 200 else []
    if close:
        return f"did you mean '{close[0]}'?"
    if len(options) <= 12 or not listed_by:
        return "expected one of: " + ", ".join(options)
    return f"{len(options)} names are known; `{listed_by}` lists them"
