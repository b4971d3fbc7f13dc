"""`hybridtree train TASK [task options]`: fit a task's skill models from its demonstrations.

The tasks and their options come from the task registry (`skills.tasks`): each task's training module
adds its own options (`add_arguments`) and does the work (`run`).
"""

from __future__ import annotations

import contextlib
from importlib import import_module

from skills.tasks import registered_tasks


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "train",
        help="fit a task's skill models from its demonstrations (prints leave-one-out fit quality)",
        description="Fit the skill models of TASK from recorded demonstrations and write the model files. "
        "`hybridtree train TASK --help` lists the task's options.",
    )
    tasks = p.add_subparsers(dest="task", metavar="TASK", required=True,
                             help="the task whose models to fit: " + ", ".join(registered_tasks()))
    for name, task in registered_tasks().items():
        if task.training is None:
            continue
        module = import_module(task.training)
        sub = tasks.add_parser(name, help=task.doc, description=getattr(module, "DESCRIPTION", task.doc))
        module.add_arguments(sub)
        sub.set_defaults(run=_with_progress(module.run))


def _one_blas_thread():
    """BLAS limited to one thread while fitting: the fits' matrices are small, and BLAS threads
    spinning on a shared machine made them 3x slower (threadpoolctl; no limit without it)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        return contextlib.nullcontext()
    return threadpool_limits(limits=1)


def _with_progress(train):
    """The task's `run(args)`, given `args.item_progress`: ItemProgress(total, what) with step(line) and
    close(), for per-item progress with the time left (the task packages do not import the executive)."""
    from executive.progress import ItemProgress

    def run(args) -> int:
        args.item_progress = ItemProgress
        with _one_blas_thread():
            return train(args)

    return run


def run(args) -> int:
    """Each task's parser sets its own `run`; this one is reached only without a task."""
    return args.run(args)
