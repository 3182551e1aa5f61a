"""Drop the asset files a wheel never names, so the GPU run's wheels fit the device tool's 64 MiB.

metaworld's wheel is 37 MB, 24 MB of it textures that none of its MJCF files (nor its Python)
names: leftovers of earlier versions. ``slim`` rewrites a wheel without the asset files (png,
stl, obj, msh) whose file name appears in none of the wheel's ``.xml`` or ``.py`` files, and
drops their lines from the wheel's RECORD; everything else is copied byte for byte.

    python benchmarks/slim_wheel.py .whl/metaworld-3.1.1-py3-none-any.whl          # in place
    python benchmarks/slim_wheel.py <wheel> --check drawer_close door_open  # and check it

``--check`` installs the slim wheel into a temporary folder and, with it first on the path,
builds every Meta-World task's environment (a missing texture or mesh fails MuJoCo's load) and
renders the named tasks, comparing each frame to the full install's (the venv's) pixel for pixel.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

ASSETS = (".png", ".stl", ".obj", ".msh")


def unused_assets(names: list[str], read) -> set[str]:
    """The asset members whose base name no ``.xml`` or ``.py`` member mentions."""
    text = "\n".join(
        read(n).decode("utf-8", "replace") for n in names if n.endswith((".xml", ".py"))
    )
    mentioned = set(re.findall(r"[\w.\-]+\.(?:png|stl|obj|msh)", text, flags=re.IGNORECASE))
    return {n for n in names if n.lower().endswith(ASSETS) and Path(n).name not in mentioned}


def slim(src: Path, dst: Path) -> tuple[int, int]:
    """Write ``dst``: ``src`` without its unused assets. Returns (files dropped, bytes dropped)."""
    with zipfile.ZipFile(src) as zin:
        names = zin.namelist()
        drop = unused_assets(names, zin.read)
        dropped = sum(zin.getinfo(n).file_size for n in drop)
        tmp = dst.with_suffix(".tmp")
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
            for info in zin.infolist():
                if info.filename in drop:
                    continue
                data = zin.read(info)
                if info.filename.endswith(".dist-info/RECORD"):
                    lines = data.decode().splitlines()
                    data = (
                        "\n".join(ln for ln in lines if ln.split(",")[0] not in drop) + "\n"
                    ).encode()
                zout.writestr(info, data)
    os.replace(tmp, dst)
    return len(drop), dropped


def check(wheel: Path, tasks: list[str]) -> None:
    """Every task builds from the slim wheel, and ``tasks`` render as from the full install."""
    import numpy as np

    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        site = Path(tmp) / "site"
        subprocess.run(
            [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-index",
             "--no-compile", "--target", str(site), str(wheel)],
            check=True,
        )  # fmt: skip
        frames = {}
        for label, first in (("full", None), ("slim", site)):
            path = [str(p) for p in (first, root) if p is not None]
            out = Path(tmp) / f"{label}.npz"
            subprocess.run(
                [sys.executable, __file__, "--render", str(out), *tasks],
                check=True, env={**os.environ, "PYTHONPATH": os.pathsep.join(path)},
            )  # fmt: skip
            frames[label] = dict(np.load(out))
    for task in tasks:
        if frames["full"][task].std() == 0:
            raise SystemExit(f"{task}: the full install's frame is blank: nothing was checked")
        same = np.array_equal(frames["full"][task], frames["slim"][task])
        print(f"{task}: frame {frames['slim'][task].shape} equal to the full wheel's: {same}")
        if not same:
            raise SystemExit(f"the slim wheel renders {task} differently")


def render(out: Path, tasks: list[str]) -> None:
    """(the check's subprocess) Build every Meta-World v3 task's env as a run does
    (:class:`rot.envs.metaworld.MetaWorldEnv`), render ``tasks`` after a reset, save the frames."""
    from rot.utils import setup_rendering

    setup_rendering()  # before MuJoCo is imported: it picks its GL backend then
    import metaworld
    import numpy as np

    from rot.envs.metaworld import MetaWorldEnv

    print(f"metaworld from {Path(metaworld.__file__).parent}", flush=True)
    frames = {}
    for env_name in sorted(metaworld.ALL_V3_ENVIRONMENTS):
        env = MetaWorldEnv(env_name, seed=0)
        env.reset()
        task = env_name.removesuffix("-v3").replace("-", "_")
        if task in tasks:
            frames[task] = env.render()
    print(f"built all {len(metaworld.ALL_V3_ENVIRONMENTS)} task envs", flush=True)
    np.savez(out, **frames)


def main() -> None:
    if sys.argv[1:2] == ["--render"]:  # the check's subprocess
        render(Path(sys.argv[2]), sys.argv[3:])
        return
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("wheel", type=Path)
    parser.add_argument("--out", type=Path, default=None, help="default: rewrite in place")
    parser.add_argument(
        "--check", nargs="+", default=None, metavar="TASK", help="then check it renders these"
    )
    args = parser.parse_args()
    before = args.wheel.stat().st_size
    out = args.out or args.wheel
    n, size = slim(args.wheel, out)
    print(f"{out.name}: dropped {n} unused asset files ({size / 2**20:.1f} MiB unpacked); "
          f"{before / 2**20:.1f} -> {out.stat().st_size / 2**20:.1f} MiB")  # fmt: skip
    if args.check:
        check(out, args.check)


if __name__ == "__main__":
    main()
