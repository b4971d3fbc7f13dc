"""Skill leaves. Importing this package registers every shipped skill (see `skills.base`)."""

from importlib import import_module

# One module per skill; add a module here when you add a skill.
_SKILL_MODULES: tuple[str, ...] = (
    "skills.approach",
    "skills.detect",
    "skills.slice",
    "skills.saw",
    "skills.chop",
)

for _module in _SKILL_MODULES:
    import_module(_module)
