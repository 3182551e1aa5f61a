"""SLURM sweeps (``hydra/launcher=slurm``): the submitit launcher; job states without accounting.

submitit learns whether a job has ended from ``sacct``, which needs SLURM's accounting database.
On a cluster without one (``AccountingStorageType=accounting_storage/none``, as on a one-node
test cluster, ``scripts/local_slurm.sh``) every ``sacct`` call fails: submitit warns on each poll
and, worse, never learns that a job was cancelled or killed, so the sweep waits forever.
:class:`SlurmSweep` (a Hydra callback) checks the cluster once and, without accounting, has
submitit read the states from ``scontrol show job`` instead (it keeps ended jobs for
``MinJobAge``, 300 s by default, longer than submitit's polls are apart). With accounting
nothing changes.

BC checkpoints a sweep lacks are pretrained as SLURM jobs too (:func:`run_jobs`, from
``rot/launch/sweep.py``), not on the machine that submits.
"""

from __future__ import annotations

import logging
import re
import subprocess
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from rot.utils import plain_dict

log = logging.getLogger(__name__)
SLURM_LAUNCHER = "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"
_RANGE = re.compile(r"^(\d+)(?:-(\d+))?$")


def accounting_enabled() -> bool:
    """Whether ``sacct`` can answer here (the cluster stores accounting)."""
    try:
        out = subprocess.run(
            ["scontrol", "show", "config"], capture_output=True, text=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return True  # cannot tell: leave submitit as it is
    match = re.search(r"^AccountingStorageType\s*=\s*(\S+)", out, re.MULTILINE)
    return match is None or match.group(1) != "accounting_storage/none"


def parse_scontrol_jobs(text: str) -> dict[str, dict[str, str]]:
    """``scontrol show job --oneliner`` output -> ``{job id: {"JobID", "State", "NodeList"}}``,
    keyed as submitit names jobs: ``<id>`` or ``<array id>_<task>``; a pending range of array
    tasks (``ArrayTaskId=2-5%2``) gives one entry per task."""
    info: dict[str, dict[str, str]] = {}
    for line in text.splitlines():
        fields = dict(tok.split("=", 1) for tok in line.split() if "=" in tok)
        if "JobId" not in fields:
            continue
        state = {
            "JobID": fields["JobId"],
            "State": fields.get("JobState", "UNKNOWN"),
            "NodeList": fields.get("NodeList", ""),
        }
        array, tasks = fields.get("ArrayJobId"), fields.get("ArrayTaskId")
        if array is None or tasks is None:
            info[fields["JobId"]] = state
            continue
        for part in tasks.split("%")[0].split(","):
            match = _RANGE.match(part)
            if match is None:
                continue
            first = int(match.group(1))
            last = int(match.group(2) or first)
            for task in range(first, last + 1):
                info[f"{array}_{task}"] = state
    return info


def _scontrol_watcher():
    """A submitit watcher that reads job states from ``scontrol`` (submitit's own, for ``sacct``,
    is :class:`submitit.slurm.slurm.SlurmInfoWatcher`)."""
    from submitit.slurm.slurm import SlurmInfoWatcher

    class ScontrolInfoWatcher(SlurmInfoWatcher):
        def _make_command(self) -> list[str] | None:
            if not self._registered - self._finished:
                return None
            return ["scontrol", "show", "job", "--oneliner"]

        def read_info(self, string: bytes | str) -> dict[str, dict[str, str]]:
            text = string.decode() if isinstance(string, bytes) else string
            return parse_scontrol_jobs(text)

    return ScontrolInfoWatcher(delay_s=60)


def use_scontrol_states_without_accounting() -> None:
    """Without accounting, point submitit's SLURM jobs at an ``scontrol`` watcher (once)."""
    from submitit.slurm.slurm import SlurmJob

    if type(SlurmJob.watcher).__name__ == "ScontrolInfoWatcher" or accounting_enabled():
        return
    log.info("SLURM accounting is off here: job states come from scontrol, not sacct")
    SlurmJob.watcher = _scontrol_watcher()


def is_slurm(launcher: DictConfig) -> bool:
    """Whether a sweep's ``hydra.launcher`` sends its jobs to SLURM (``hydra/launcher=slurm``)."""
    return launcher.get("_target_") == SLURM_LAUNCHER


class SlurmSweep(Callback):
    """Hydra callback (``cfgs/train_rot.yaml``, ``pretrain_bc.yaml``), before a SLURM sweep sends
    its jobs: refuses a sweep over ``obs_type`` (one job array has one set of resources, and
    they follow ``obs_type``), and reads job states from ``scontrol`` where the cluster has no
    accounting."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        if not is_slurm(config.hydra.launcher):
            return
        from rot.launch.multirun import job_overrides

        obs_types = {
            o.split("=", 1)[1]
            for job in job_overrides(config)
            for o in job
            if o.startswith("obs_type=")
        }
        if len(obs_types) > 1:
            # Hydra turns a callback's exceptions into warnings; SystemExit stops the sweep.
            raise SystemExit(
                f"error: this SLURM sweep mixes obs_type={','.join(sorted(obs_types))}, but its "
                f"jobs share one set of resources (slurm.<obs_type>, rot/run_settings.py: "
                f"SlurmSettings): send one sweep per obs_type"
            )
        use_scontrol_states_without_accounting()


def executor(launcher: DictConfig, folder: str | Path):
    """A submitit SLURM executor with the resources of ``launcher`` (a resolved
    ``hydra.launcher`` of ``hydra/launcher=slurm``), writing its job files under ``folder``."""
    import submitit
    from hydra_plugins.hydra_submitit_launcher.config import BaseQueueConf

    params = plain_dict(launcher)
    params.pop("_target_", None)
    params.pop("submitit_folder", None)
    max_num_timeout = params.pop("max_num_timeout", 0)
    ex = submitit.AutoExecutor(
        folder=str(folder), cluster="slurm", slurm_max_num_timeout=max_num_timeout
    )
    base = set(OmegaConf.structured(BaseQueueConf).keys())
    ex.update_parameters(**{k if k in base else f"slurm_{k}": v for k, v in params.items()})
    return ex


def run_jobs(launcher: DictConfig, folder: str | Path, fn, *arg_lists: list[Any]) -> list[Any]:
    """Run ``fn(*args)`` for each ``args`` of ``zip(*arg_lists)`` as one SLURM job array with
    ``launcher``'s resources; wait for all and return their results (raises if one failed)."""
    use_scontrol_states_without_accounting()
    jobs = executor(launcher, folder).map_array(fn, *arg_lists)
    log.info("submitted %d job(s): %s", len(jobs), " ".join(j.job_id for j in jobs))
    return [job.result() for job in jobs]
