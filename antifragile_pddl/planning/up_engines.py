"""unified-planning's Fast Downward engines, each run kept in its own directory.

up-fast-downward 1.0.0 lets the driver write ``output.sas`` into the working
directory of the calling process, so two calls at once (the Manager's
concurrent empowering task, a batch run) overwrite each other's task.  These
subclasses put that file beside the plan file, in the engine's temporary
directory, which unified-planning deletes after the call.
"""

import os

from up_fast_downward import FastDownwardOptimalPDDLPlanner, FastDownwardPDDLPlanner


class _OwnDirectory:
    def _base_cmd(self, plan_filename: str):
        cmd = super()._base_cmd(plan_filename)
        return cmd + ["--sas-file", os.path.join(os.path.dirname(plan_filename), "output.sas")]


class IsolatedFastDownward(_OwnDirectory, FastDownwardPDDLPlanner):
    pass


class IsolatedFastDownwardOptimal(_OwnDirectory, FastDownwardOptimalPDDLPlanner):
    pass
