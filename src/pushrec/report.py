"""``report.html``: one self-contained page per run, readable from disk with no server.

The page holds the run's command line, its summary next to the paper's numbers (where the
experiment has them), every figure and film strip of the run directory embedded as base64 PNG,
the resolved config (collapsed) and the list of the directory's files. The paper's numbers live
here, in :data:`PAPER`, and nowhere else in the code.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pushrec.tracking import flatten

REPORT = "report.html"


@dataclass(frozen=True)
class PaperNumber:
    """One of the paper's results.

    Args:
        value: the paper's number, in the summary's units.
        label: what it is, for the table.
        of: summary key of the total a count is out of (shown ``n/N``), or None.
        approx: the paper gives it only roughly (read off a figure).
        percent: show as a percentage (a rate in [0, 1]).
    """

    value: float
    label: str
    of: str | None = None
    approx: bool = False
    percent: bool = False


# The paper's results (DESIGN.md, "The paper's protocols and results"), by the summary's
# ``experiment`` and summary key. Off-line: 180 test pushes; on-line: 4000 trials.
PAPER: dict[str, dict[str, PaperNumber]] = {
    "offline": {
        "train.trials": PaperNumber(11250, "training trials"),
        "test.trials": PaperNumber(180, "test pushes"),
        "test.lipm.stopped": PaperNumber(1, "test pushes stopped, pure LIPM", of="test.trials"),
        "test.learned.stopped": PaperNumber(
            45, "test pushes stopped, learned (paper: its cubic fit)", of="test.trials"
        ),
        "test.lipm.mse_stopping_error": PaperNumber(
            0.137, "mean squared stopping error, pure LIPM (J²/kg²)"
        ),
        "test.learned.mse_stopping_error": PaperNumber(
            0.0192, "mean squared stopping error, learned (J²/kg²)"
        ),
    },
    "online": {
        "pre.trials": PaperNumber(1000, "trials before learning"),
        "learning.trials": PaperNumber(2000, "trials with learning on"),
        "post.trials": PaperNumber(1000, "trials after learning"),
        "pre.success_rate": PaperNumber(0.6, "success before learning", approx=True, percent=True),
        "post.success_rate": PaperNumber(0.9, "success after learning", approx=True, percent=True),
    },
}

_CSS = """
body{font:15px/1.45 system-ui,sans-serif;margin:2em auto;max-width:1100px;padding:0 1em;
color:#222}
h1{font-size:1.5em;margin-bottom:.2em}h2{font-size:1.15em;margin-top:1.6em;
border-bottom:1px solid #ddd}
.meta{color:#555}code,pre{font:13px/1.4 ui-monospace,monospace;background:#f5f5f5}
pre{padding:.6em;overflow-x:auto;white-space:pre-wrap}
table{border-collapse:collapse;font-size:14px}td,th{padding:.25em .8em;
border-bottom:1px solid #eee;text-align:left}td.n{text-align:right;
font-variant-numeric:tabular-nums}th{background:#fafafa}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{color:#555;font-size:13px}
"""


def _number(value: Any, *, percent: bool = False) -> str:
    if isinstance(value, bool) or value is None:
        return str(value).lower() if isinstance(value, bool) else "n/a"
    if isinstance(value, int):
        return f"{value:,}"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "n/a"
        return f"{100 * value:.1f} %" if percent else f"{value:.4g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_number(v) for v in value) + "]"
    return str(value)


def _shown(value: Any, total: Any, number: PaperNumber | None) -> str:
    """A summary value as the table shows it (``n/N`` for counts out of a total)."""
    if number is not None and number.of is not None and total is not None:
        return f"{_number(value)}/{_number(total)}"
    return _number(value, percent=bool(number and number.percent))


def summary_rows(summary: Mapping[str, Any]) -> list[tuple[str, str, str, str]]:
    """(key, what, this run, paper) rows: the paper's numbers first, then every other value."""
    flat = flatten(summary)
    paper = PAPER.get(str(summary.get("experiment")), {})
    rows = []
    for key, number in paper.items():
        if key not in flat:
            continue
        total = flat.get(number.of) if number.of else None
        mine = _shown(flat[key], total, number)
        theirs = _number(number.value, percent=number.percent)
        if number.of:
            theirs = f"{theirs}/{_number(paper[number.of].value)}"
        rows.append((key, number.label, mine, ("≈ " if number.approx else "") + theirs))
    rows += [
        (k, "", _number(v, percent=k.endswith("success_rate")), "")
        for k, v in flat.items()
        if k not in paper
    ]
    return rows


def _image(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    name = html.escape(path.name)
    return (
        f'<figure><img alt="{name}" src="data:image/png;base64,{data}">'
        f"<figcaption>{name}</figcaption></figure>"
    )


def render(
    *,
    title: str,
    command: str,
    launched_by: str | None,
    summary: Mapping[str, Any],
    config_yaml: str,
    images: Sequence[Path],
    files: Sequence[str],
    tracking: str | None = None,
) -> str:
    """The page as a string (see :func:`write_report`)."""
    e = html.escape
    rows = summary_rows(summary)
    has_paper = any(r[3] for r in rows)
    head = (
        "<tr><th>key</th><th>what</th><th>this run</th><th>paper</th></tr>"
        if has_paper
        else "<tr><th>key</th><th>this run</th></tr>"
    )
    cells = []
    for i, (k, w, v, p) in enumerate(rows):
        if not has_paper:
            cells.append(f"<tr><td><code>{e(k)}</code></td><td class=n>{e(v)}</td></tr>")
            continue
        if not p and (i == 0 or rows[i - 1][3]):
            cells.append('<tr><th colspan="4">the other numbers of the summary</th></tr>')
        cells.append(
            f"<tr><td><code>{e(k)}</code></td><td>{e(w)}</td><td class=n>{e(v)}</td>"
            f"<td class=n>{e(p)}</td></tr>"
        )
    body = "".join(cells)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{e(title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{e(title)}</h1>",
        '<p class="meta">pushrec run report'
        + (f" · MLflow {e(tracking)}" if tracking else " · not tracked")
        + "</p>",
        "<h2>Command</h2>",
        f"<pre>{e(command)}</pre>",
    ]
    if launched_by:
        parts.append(f"<p>one job of</p><pre>{e(launched_by)}</pre>")
    parts += ["<h2>Summary</h2>", f"<table>{head}{body}</table>"]
    if has_paper:
        parts.append(
            '<p class="meta">paper: <i>Learning Capture Points for Humanoid Push Recovery</i>, '
            "at its scale (off-line: 180 test pushes; on-line: 4000 trials); "
            "≈: read off its figures.</p>"
        )
    if images:
        parts.append("<h2>Figures</h2>")
        parts += [_image(p) for p in images]
    parts += [
        "<h2>Configuration</h2>",
        "<details><summary>resolved config (YAML)</summary>",
        f"<pre>{e(config_yaml)}</pre></details>",
        "<h2>Files</h2><ul>",
        *(f'<li><a href="{e(f)}">{e(f)}</a></li>' for f in files),
        "</ul></body></html>",
    ]
    return "\n".join(parts) + "\n"


def write_report(
    out_dir: Path,
    *,
    title: str,
    command: str,
    summary: Mapping[str, Any],
    config_yaml: str,
    launched_by: str | None = None,
    tracking: str | None = None,
) -> Path:
    """Write ``out_dir/report.html``: every PNG of ``out_dir`` embedded, no outside reference.

    Args:
        out_dir: the run directory.
        title: page title (the run's name).
        command: the command line that reproduces the run.
        summary: the experiment's summary (nested or dotted keys).
        config_yaml: the resolved config as YAML.
        launched_by: the multirun command this run was one job of.
        tracking: where the run is tracked (MLflow experiment and run id).

    Returns:
        The page's path.
    """
    images = sorted(out_dir.glob("*.png"))
    files = sorted(
        str(p.relative_to(out_dir)) for p in out_dir.rglob("*") if p.is_file() and p.name != REPORT
    )
    page = render(
        title=title,
        command=command,
        launched_by=launched_by,
        summary=summary,
        config_yaml=config_yaml,
        images=images,
        files=files,
        tracking=tracking,
    )
    path = out_dir / REPORT
    path.write_text(page, encoding="utf-8")
    return path
