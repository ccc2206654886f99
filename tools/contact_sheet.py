"""Write docs pictures of the sensors: a contact sheet PNG and an episode GIF.

    python tools/contact_sheet.py --out docs/contact_sheet.png [--gif docs/episode.gif]

Uses the real towns through the world when it imports, else the fixture town.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from arl.api import (WEATHERS, OneLineParser, contact_sheet, episode_gif, fixture_frames,  # noqa: E402
                     friendly_errors, world_frames)


def main(argv=None) -> int:
    ap = OneLineParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/contact_sheet.png")
    ap.add_argument("--gif", default="docs/episode.gif", help="'' to skip")
    ap.add_argument("--towns", nargs="+", default=["town01", "town02"])
    ap.add_argument("--weathers", nargs="+", default=list(WEATHERS))
    ap.add_argument("--steps", nargs="+", type=int, default=[60, 240],
                    help="simulator steps at which the sheet's frames are taken")
    ap.add_argument("--fixture", action="store_true", help="use the fixture town")
    ap.add_argument("--scale", type=int, default=2)
    args = ap.parse_args(argv)

    real = not args.fixture
    if real:
        try:
            towns = [world_frames(t, tuple(args.steps)) for t in args.towns]
        except ImportError as exc:
            print(f"world not available ({exc}); using the fixture town")
            real = False
    if not real:
        towns = [fixture_frames(style, len(args.steps)) for style in args.towns]
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    contact_sheet(towns, tuple(args.weathers), args.scale).save(args.out)
    print(f"wrote {args.out}")
    if args.gif and real:
        n = episode_gif(args.gif, town=args.towns[0], scale=args.scale)
        print(f"wrote {args.gif} ({n} frames)")
    return 0


if __name__ == "__main__":
    with friendly_errors():
        raise SystemExit(main())
