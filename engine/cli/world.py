"""``sbl world [WORLD]``: look at what a world's robot perceives, and at pictures of it."""

from __future__ import annotations

import argparse
import sys

from engine.cli import UsageError, finite_number, path_arg, seed_arg

POSE_FRAME = (
    "The pose frame: inches from the south-west corner of the box, x east (to the right in "
    "the overhead view), y north (up); HEADING in degrees counter-clockwise from east "
    "(0 east, 90 north, 180 west, 270 south)."
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "world",
        help="show the scenes a world's robot perceives, and write pictures of them",
        description=(
            "Reset WORLD (an arena script or a scripted world; the built-in water maze when "
            "omitted), print the scene the robot perceives as a 'scene' statement, then do each "
            "action of --do and print the scene after it. The IR range is the 'range' percept. "
            "--camera and --overhead write pictures of the last state, each in the format its "
            "file's extension names (.png, .jpg ...). " + POSE_FRAME
        ),
        epilog=("example: sbl world --do forward,forward,left --camera cam.png --overhead top.png"),
    )
    p.add_argument(
        "world", nargs="?", metavar="WORLD", help="a world file (default: the built-in water maze)"
    )
    p.add_argument(
        "--seed", type=seed_arg, default=0, help="the seed of the world's generator (default 0)"
    )
    p.add_argument(
        "--pose",
        metavar="X,Y,HEADING",
        help="put the robot here after the reset: inches from the south-west corner (x east, "
        "y north), heading in degrees counter-clockwise from east (0 east, 90 north); "
        "in a scripted world, a state name",
    )
    p.add_argument(
        "--do", metavar="ACTION,ACTION,...", default="", help="actions to take, in order"
    )
    p.add_argument(
        "--camera", type=picture_arg, metavar="PNG",
        help="write what the camera sees last to this picture file, in the format its extension "
        f"names ({', '.join(PICTURE_FORMATS)})",
    )
    p.add_argument(
        "--overhead",
        type=picture_arg,
        metavar="PNG",
        help="write the arena from above (walls, hidden platform, trajectory) to this picture file",
    )
    p.set_defaults(func=run)


def _pose(text: str) -> tuple[float, float, float]:
    parts = [t.strip() for t in text.split(",")]
    if len(parts) != 3:
        raise UsageError(f"--pose takes X,Y,HEADING (three numbers), not '{text}'")
    try:
        x, y, h = (finite_number(t) for t in parts)
    except ValueError:
        raise UsageError(f"--pose takes X,Y,HEADING (three finite numbers), not '{text}'") from None
    return (x, y, h)


#: the picture formats --camera and --overhead write, by the file's extension (opencv's encoders)
PICTURE_FORMATS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


def picture_arg(text: str) -> str:
    """A picture file to write: not empty, and its extension names a format we write."""
    from pathlib import Path

    path_arg(text)
    ext = Path(text).suffix.lower()
    if ext not in PICTURE_FORMATS:
        said = f"'{ext}'" if ext else "no extension"
        raise argparse.ArgumentTypeError(
            f"'{text}' has {said}; a picture is written in the format its extension names: "
            + ", ".join(PICTURE_FORMATS)
        )
    return text


def _write_png(path: str, image, what: str) -> None:
    """Write the picture in the format its extension names (PNG for .png, JPEG for .jpg ...)."""
    from pathlib import Path

    import cv2

    from sbl_lang.files import write_bytes_atomic

    ext = Path(path).suffix.lower()
    ok, data = cv2.imencode(ext, cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    if not ok:  # pragma: no cover - opencv encodes a uint8 image in each of PICTURE_FORMATS
        raise UsageError(f"could not encode the {what} picture as {ext}")
    try:
        write_bytes_atomic(path, data.tobytes())
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None


def run(args: argparse.Namespace) -> int:
    import sbl_lang
    from worlds import load_world
    from worlds.events import text_of

    world = load_world(args.world)
    actions = [a.strip() for a in args.do.split(",") if a.strip()] if args.do else []
    if args.do and not actions:
        raise UsageError("--do takes action names separated by commas")
    scripted = "camera" not in world.render_modes
    if scripted and (args.camera or args.overhead):
        raise UsageError(f"{world.name} is a scripted world: it has no camera or overhead pictures")
    for a in actions:
        if a not in world.actions and not _added_later(world, a):
            raise UsageError(
                f"unknown action '{a}' (the actions of {world.name} are {', '.join(world.actions)})"
            )

    out = sys.stdout
    scene = world.reset(seed=args.seed)
    applied = world.applied
    if args.pose:
        if scripted:
            try:
                scene = world.set_state(args.pose.strip())  # type: ignore[attr-defined]
            except ValueError as e:
                raise UsageError(f"--pose: {e}") from None
        else:
            try:
                scene = world.set_pose(_pose(args.pose))  # type: ignore[attr-defined]
            except ValueError as e:
                raise UsageError(f"--pose: {e}") from None
    out.write(f"# {world.name}, seed {args.seed}, trial {world.trial}, step 0: {_state(world)}\n")
    _events(out, applied, text_of)
    out.write(sbl_lang.dumps(scene.renamed("t0")) + "\n")
    for i, a in enumerate(actions, 1):
        try:
            scene = world.act(a)
        except ValueError as e:
            raise UsageError(f"step {i}: {e}") from None
        out.write(f"# {a}: {_state(world)}\n")
        _events(out, world.applied, text_of)
        out.write(sbl_lang.dumps(scene.renamed(f"t{i}")) + "\n")
    if args.camera:
        _write_png(args.camera, world.render("camera"), "camera")
        print(f"# camera picture: {args.camera}", file=out)
    if args.overhead:
        _write_png(args.overhead, world.render("overhead"), "overhead")
        print(f"# overhead picture: {args.overhead}", file=out)
    return 0


def _added_later(world, action: str) -> bool:
    """Is the action added by one of the world's scheduled events?"""
    from worlds import events as E

    for ev in world.spec.events:
        try:
            fault = E.parse(ev)
        except E.EventError:
            continue
        if isinstance(fault, E.AddAction) and fault.action == action:
            return True
    return False


def _state(world) -> str:
    s = world.describe_state()
    return s + (", on the goal" if world.goal else "")


def _events(out, applied, text_of) -> None:
    for ev in applied:
        out.write(f"# event at {ev.clock} {ev.at}: {text_of(ev)}\n")
