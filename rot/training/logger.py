"""CSV + TensorBoard logging with namespaced keys (``train/``, ``eval/``, ``ot/``, ``bc/``,
``time/``), one-line console summaries, the per-episode update averages and timers, and the
update trace (``trace_updates``)."""

from __future__ import annotations

import contextlib
import csv
import time
from collections import defaultdict
from pathlib import Path


class CSVLog:
    """Append-only CSV. A row with keys not seen before rewrites the file with the union header
    (rare: e.g. update metrics appear once the seed frames are over)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fields: list[str] | None = None
        self.rows = 0
        if path.exists() and path.stat().st_size > 0:
            with path.open(newline="") as f:
                reader = csv.reader(f)
                self._fields = next(reader, None)
                self.rows = sum(1 for _ in reader)

    def truncate(self, rows: int) -> None:
        """Keep the first ``rows`` rows (those written before a checkpoint), atomically."""
        if self._fields is None or self.rows <= rows:
            return
        self._rewrite(self._read()[:rows])
        self.rows = rows

    def _read(self) -> list[dict]:
        with self.path.open(newline="") as f:
            return list(csv.DictReader(f))

    def _rewrite(self, rows: list[dict]) -> None:
        """Replace the file with ``rows`` under the current header, atomically."""
        tmp = self.path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self._fields or [])
            writer.writeheader()
            writer.writerows(rows)
        tmp.replace(self.path)

    def write(self, row: dict[str, float]) -> None:
        if self._fields is not None and not set(row) <= set(self._fields):
            old_rows = self._read()
            self._fields = self._fields + [k for k in row if k not in self._fields]
            self._rewrite(old_rows)
        new = self._fields is None
        fields = self._fields = list(row) if self._fields is None else self._fields
        with self.path.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=fields)
            if new:
                writer.writeheader()
            writer.writerow(row)
        self.rows += 1


class Logger:
    """Writes ``train.csv``, ``eval.csv`` and TensorBoard events under ``run_dir``.

    Rows are dicts of namespaced keys; ``frame`` and ``step`` are always written (frames =
    env steps = agent steps x action repeat).
    """

    def __init__(
        self, run_dir: str | Path, use_tensorboard: bool = True, purge_step: int | None = None
    ) -> None:
        self.run_dir = Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self._csv = {name: CSVLog(self.run_dir / f"{name}.csv") for name in ("train", "eval")}
        self._tb = None
        if use_tensorboard:  # purge_step: on resume, events at or after it are dropped
            from torch.utils.tensorboard import SummaryWriter

            self._tb = SummaryWriter(str(self.run_dir / "tb"), purge_step=purge_step)

    def rows(self) -> dict[str, int]:
        """Rows written per CSV (stored in checkpoints: the log position)."""
        return {name: log.rows for name, log in self._csv.items()}

    def truncate(self, rows: dict[str, int]) -> None:
        """Back to a checkpoint's log position: later rows were from the killed run's tail."""
        for name, n in rows.items():
            self._csv[name].truncate(int(n))

    def log(self, kind: str, frame: int, step: int, metrics: dict[str, float]) -> None:
        """Log ``metrics`` (namespaced keys) to ``<kind>.csv`` and TensorBoard."""
        row: dict[str, float] = {"frame": frame, "step": step}
        prefix = f"{kind}/"
        row.update(
            {(k[len(prefix) :] if k.startswith(prefix) else k): v for k, v in metrics.items()}
        )
        self._csv[kind].write(row)
        if self._tb is not None:
            for k, v in metrics.items():
                key = k if "/" in k else f"{kind}/{k}"
                self._tb.add_scalar(key, v, frame)

    def close(self) -> None:
        if self._tb is not None:
            self._tb.close()


def summary_line(kind: str, frame: int, metrics: dict[str, float], keys: list[str]) -> str:
    parts = [f"{kind:5s} frame {frame:>8d}"]
    for k in keys:
        if k in metrics:
            v = metrics[k]
            parts.append(f"{k.split('/')[-1]} {v:.3g}" if isinstance(v, float) else f"{k} {v}")
    return " | ".join(parts)


def duration(seconds: float) -> str:
    """``3h05m``, ``4m20s``, ``12s``; ``?`` when unknown (no rate yet)."""
    if not seconds < float("inf") or seconds < 0:
        return "?"
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


def progress(done: int, total: int, done_at_start: int, elapsed: float) -> str:
    """``done/total (p%), ETA ...``: the rate is this process's (a resumed run counts from its
    checkpoint), the ETA the time to ``total`` at that rate (an early stop ends sooner)."""
    rate = (done - done_at_start) / elapsed if elapsed > 0 else 0.0
    eta = (total - done) / rate if rate > 0 else float("inf")
    pct = 100.0 * done / total if total > 0 else 100.0
    return f"{done}/{total} ({pct:.0f}%), ETA {duration(max(eta, 0.0))}"


class UpdateTrace:
    """Every metric of the first ``limit`` agent updates, one CSV row each (``trace_updates``):
    the handoff diagnosis (lambda, BC loss, Q(pi) - Q(pi_BC), TD loss, the actor's step)."""

    def __init__(self, path: Path, limit: int) -> None:
        self.path, self.limit = Path(path), int(limit)
        self.rows: list[dict[str, float]] = []
        self.written = False

    def add(self, step: int, frame: int, metrics: dict[str, float]) -> None:
        if self.written:
            return
        if len(self.rows) < self.limit:
            self.rows.append({"update": len(self.rows), "step": step, "frame": frame, **metrics})
        if len(self.rows) == self.limit:
            self.write()

    def write(self) -> None:
        if self.written or not self.rows:
            return
        keys: list[str] = []
        for row in self.rows:  # critic warm-up rows lack the actor's keys
            keys += [k for k in row if k not in keys]
        with open(self.path, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=keys, restval="")
            writer.writeheader()
            writer.writerows(self.rows)
        self.written = True
        self.rows = []


class EpisodeStats:
    """Per-episode averages of update metrics and cumulative time per stage (``time/*``)."""

    def __init__(self) -> None:
        self.update_sums: dict[str, float] = defaultdict(float)
        self.update_counts: dict[str, int] = defaultdict(int)  # per key: warm-up has no actor keys
        self.timers: dict[str, float] = defaultdict(float)
        self.start = self.last_time = time.perf_counter()
        self.last_frame = 0

    @contextlib.contextmanager
    def timed(self, name: str):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.timers[name] += time.perf_counter() - t0

    def add_update(self, metrics: dict[str, float]) -> None:
        for k, v in metrics.items():
            self.update_sums[k] += v
            self.update_counts[k] += 1

    def flush(self, frame: int) -> dict[str, float]:
        """Metrics since the last flush (update averages, frames/s) and cumulative timers."""
        row = {k: v / self.update_counts[k] for k, v in self.update_sums.items()}
        now = time.perf_counter()
        row["time/fps"] = (frame - self.last_frame) / max(now - self.last_time, 1e-9)
        row["time/total"] = now - self.start
        row.update({f"time/{k}": v for k, v in self.timers.items()})
        self.last_time, self.last_frame = now, frame
        self.update_sums.clear()
        self.update_counts.clear()
        return row


def eval_keys(has_success: bool) -> list[str]:
    """The eval metrics a console line shows: the success rates only where the suite reports
    success (``suite.has_success``; a suite without one would show a meaningless 0)."""
    rates = ["eval/success_rate", "eval/success_rate_strict"] if has_success else []
    return [*rates, "eval/episode_reward"]


def eval_result(metrics: dict[str, float], has_success: bool) -> str:
    """``success_rate 0.60 episode_reward 512.3`` (no success rate without ``has_success``)."""
    rate = f"success_rate {metrics['eval/success_rate']:.2f} " if has_success else ""
    return f"{rate}episode_reward {metrics['eval/episode_reward']:.1f}"
