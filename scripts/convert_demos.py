"""Import 2022-ROT-format demos (``expert_demos.pkl``) into our npz format, without executing
anything in the pickle.

    python scripts/convert_demos.py old/expert_demos.pkl --suite metaworld --task hammer \\
        [--demo-path expert_demos/metaworld/hammer/demos.npz] [--frame-stack 3] [--successful]
"""

from __future__ import annotations

import argparse


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("pickle")
    parser.add_argument("--suite", required=True)
    parser.add_argument("--task", required=True)
    parser.add_argument("--demo-path", default=None, help="default: expert_demos/<suite>/<task>/")
    parser.add_argument("--frame-stack", type=int, default=3)
    parser.add_argument(
        "--successful", action="store_true", help="mark every demo successful at its last step"
    )
    parser.add_argument("--debug", action="store_true", help="a refused file raises with its trace")
    args = parser.parse_args()
    from rot.launch.cli import user_errors

    hint = "(--debug shows the traceback)"
    with user_errors({"debug": args.debug}, hint):  # a refused or malformed pickle: one line
        convert_file(args)


def convert_file(args: argparse.Namespace) -> None:
    from rot import paths
    from rot.data.demos import load_demos, save_demos
    from rot.data.legacy_demos import convert, load_pickle

    out = (
        paths.resolve(args.demo_path)
        if args.demo_path
        else paths.demo_path("expert_demos", args.suite, args.task)
    )
    demos = convert(
        load_pickle(args.pickle), args.suite, args.task, args.frame_stack, args.successful
    )
    save_demos(out, demos)
    back = load_demos(out, suite=args.suite, task=args.task)  # the validator's check
    print(
        f"wrote {len(back)} demos of {back.actions.shape[1]} steps "
        f"(the last 2022 action of each dropped: its next observation was not recorded) to {out}"
    )


if __name__ == "__main__":
    main()
