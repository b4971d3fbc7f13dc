"""Skill leaves, conditions, control and learning.

Skills and conditions register themselves when their modules are imported; `skills.tasks` lists the
shared modules and the task packages, and `skills.base.registered_skills()` imports them on demand.
"""

from skills.compiled_cache import use_cache_folder

use_cache_folder()  # before any kernel is compiled (see skills.compiled_cache)
