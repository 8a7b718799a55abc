"""The `selfcause lesson` command: the lesson as one standalone HTML file.

    selfcause lesson --out lesson.html
"""

from __future__ import annotations

import sys

from .common import UsageError, add_command


def register(sub) -> None:
    """Add the lesson subparser to ``sub``."""
    p = add_command(sub, "lesson", cmd_lesson,
                    "write the lesson (the /lesson page) as one standalone HTML file")
    p.add_argument("--out", required=True, metavar="FILE.html", help="the file to write")


def cmd_lesson(args) -> None:
    """Write the explorer's lesson, every step with its text, guess and live figure, as one HTML file with
    plotly.js inside: it opens from disk, with no server and no network."""
    from selfcause.core.atomic import write_text_atomic
    from selfcause.core.paths import absolute
    from selfcause.lesson.handout import lesson_html
    from selfcause.lesson.steps import step_count

    if not args.out.endswith((".html", ".htm")):
        raise UsageError(f"--out: expected a .html file, got {args.out!r}")
    if not absolute(args.out).parent.is_dir():
        raise UsageError(f"--out: folder {absolute(args.out).parent} does not exist")
    text = lesson_html()
    write_text_atomic(args.out, text)
    print(f"selfcause lesson: wrote {args.out} ({step_count()} steps, {len(text.encode()) / 1e6:.1f} MB)",
          file=sys.stderr)
