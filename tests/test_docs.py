"""The documentation builds without warnings (``mkdocs build --strict``), its
generated pages cover every registered component and config key, and every
command shown in a fenced code block of README.md and docs/*.md works.

The commands are read from the markdown and run in a scratch folder, each at a
tiny size: ``mpsframe run`` to t = 0.002 s, studies with the first value of each
axis, validation cases to t = 0.002 s; benchmark scripts are checked with
``--help`` (every option the docs use must exist). A command whose prefix is not
in ``HANDLERS`` fails the test, so a new command in the docs needs a handler here.
"""

import contextlib
import io
import math
import re
import runpy
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC_FILES = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
#: fenced blocks whose lines are commands ("" = no language given)
COMMAND_LANGS = {"", "bash", "sh", "shell", "console"}
#: environment variables a documented command may set (the test runs with NUMBA_NUM_THREADS=1 anyway)
ALLOWED_ENV = {"NUMBA_NUM_THREADS", "OMP_WAIT_POLICY", "KMP_BLOCKTIME", "OMP_PROC_BIND", "MPSFRAME_FASTMATH"}
TINY_END = 0.002  # [s] simulated time of every documented run
TINY_EVERY = 0.001


def test_mkdocs_build_strict(tmp_path):
    pytest.importorskip("mkdocs")
    site = tmp_path / "site"
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(site)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    from mpsframe.plugins import KINDS, get_registry

    reg = get_registry()
    for kind in KINDS:
        html = (site / "components" / kind / "index.html").read_text()
        for name in reg.names(kind):
            assert f'id="{name.lower()}"' in html or name in html, f"{kind} {name} missing from its page"
    config = (site / "config" / "index.html").read_text()
    for key in ("scene.spacing", "time.end", "output.every", "pressure.sound_speed", "viscosity.mu", "kernel.re"):
        assert key in config
    assert (site / "validation" / "index.html").exists()
    assert (site / "benchmarks" / "index.html").exists()
    assert (ROOT / "docs" / "validation" / "dam_break_front_position.png").exists()
    assert (ROOT / "docs" / "validation" / "dam_break_snapshot_pressure.png").exists()


def test_docstring_to_markdown():
    sys.path.insert(0, str(ROOT / "docs" / "hooks"))
    try:
        import mpsframe_docs as gen
    finally:
        sys.path.pop(0)
    md = gen.docstring_md('''Summary with n* < beta n0 and <lap u>_i.

    Parameters
    ----------
    x : float
        The value [m],
        on two lines.
    y : int

    Steps::

        a = b * c
        d = e
    ''')
    assert "n\\* &lt; beta n0" in md and "&lt;lap u&gt;_i" in md
    assert "**Parameters**" in md and "- `x` (float): The value \\[m\\], on two lines." in md and "- `y` (int)" in md
    assert "```text\na = b * c\nd = e\n```" in md
    assert gen.escape(":class:`~mpsframe.x.Y`") == "`mpsframe.x.Y`"


# ---------------------------------------------------------------------------
# Commands in the markdown
# ---------------------------------------------------------------------------
@dataclass
class Command:
    file: str  # relative to the repository
    line: int
    text: str  # as written (continuation lines joined)
    argv: list  # without leading VAR=value assignments and comments
    env: dict

    def __str__(self):
        return f"{self.file}:{self.line}: {self.text}"


def fenced_blocks(text):
    """(language, first line number, lines) of every fenced code block of a markdown text."""
    blocks, lang, start, lines = [], None, 0, []
    for i, line in enumerate(text.splitlines(), 1):
        m = re.match(r"^\s*```\s*([\w+-]*)\s*$", line)
        if m and lang is None:
            lang, start, lines = m.group(1).lower(), i + 1, []
        elif m and not m.group(1):
            blocks.append((lang, start, lines))
            lang = None
        elif lang is not None:
            lines.append(line)
    return blocks


def commands_in(path):
    """The shell commands of the command blocks of one markdown file: continuation lines
    joined, comments dropped, ``a && b`` split, leading ``VAR=value`` kept apart."""
    out = []
    rel = str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else path.name
    for lang, start, lines in fenced_blocks(path.read_text()):
        if lang not in COMMAND_LANGS:
            continue
        i = 0
        while i < len(lines):
            first, text = start + i, lines[i]
            while text.rstrip().endswith("\\") and i + 1 < len(lines):
                i += 1
                text = text.rstrip()[:-1] + " " + lines[i].strip()
            i += 1
            tokens = shlex.split(text, comments=True)
            while tokens:
                cut = tokens.index("&&") if "&&" in tokens else len(tokens)
                part, tokens = tokens[:cut], tokens[cut + 1:]
                env = {}
                while part and re.match(r"^[A-Z_][A-Z0-9_]*=", part[0]):
                    k, v = part.pop(0).split("=", 1)
                    env[k] = v
                if part:
                    out.append(Command(rel, first, text.strip(), part, env))
    return out


def all_commands():
    return [c for f in DOC_FILES for c in commands_in(f)]


MISLABELLED = re.compile(r"^\s*(\$ )?([A-Z_]+=\S+\s+)*(mpsframe \S+|python \S+\.py|python -m \S+|pip install|pytest)\s.*(\s--?\w|\.nc\b|\.ya?ml\b)")


def test_no_command_hides_in_a_text_block():
    """A command in a ```text (or other non-command) block would escape the checks below."""
    bad = []
    for f in DOC_FILES:
        for lang, start, lines in fenced_blocks(f.read_text()):
            if lang in COMMAND_LANGS or lang in ("python", "yaml", "toml", "json"):
                continue
            bad += [f"{f.relative_to(ROOT)}:{start + k}: {l}" for k, l in enumerate(lines) if MISLABELLED.match(l)]
    assert not bad, "commands in a non-command block (use ```bash):\n" + "\n".join(bad)


def test_the_readme_states_the_ci_test_command():
    ci = [l.strip() for l in (ROOT / ".ci" / "run").read_text().splitlines()]
    readme = [" ".join(c.argv) for c in commands_in(ROOT / "README.md")]
    assert "python -m pytest -q" in ci and "python -m pytest -q" in readme
    assert len((ROOT / "README.md").read_text().splitlines()) <= 160


def test_command_extraction(tmp_path):
    md = tmp_path / "probe.md"
    md.write_text('text\n\n```bash\nNUMBA_NUM_THREADS=1 mpsframe run a.yaml \\\n  --set "x={a: 1}"   # note\n'
                'pip install -e . && mpsframe plugins\n# a comment\n```\n\n```text\nmpsframe run b.yaml\n```\n')
    cmds = commands_in(md)
    assert [c.argv for c in cmds] == [["mpsframe", "run", "a.yaml", "--set", "x={a: 1}"], ["pip", "install", "-e", "."],
                                      ["mpsframe", "plugins"]]
    assert cmds[0].env == {"NUMBA_NUM_THREADS": "1"} and cmds[0].line == 4 and cmds[2].line == 6
    assert handler_for(["mpsframe", "run"]) is not None and handler_for(["mpsframe", "frobnicate"]) is None
    assert handler_for(["python", "benchmarks/bench_scale.py"]) is not None and handler_for(["ls"]) is None


# --- handlers: one per command prefix ---------------------------------------
class Ctx:
    """The scratch folder the documented commands run in, in document order (a later
    command may read what an earlier one wrote, as a reader following the docs would)."""

    def __init__(self, work: Path):
        self.work = work
        self.help_text = {}
        self.written = {}  # output file -> the page whose documented run wrote it
        self.cluster = None  # one Dask cluster for every documented study (its start-up dominates a tiny study)
        for d in ("configs", "plugins", "benchmarks"):  # read-only inputs; outputs (docs/..., *.nc) stay here
            (work / d).symlink_to(ROOT / d, target_is_directory=True)
        for d in ("docs/validation", "docs/studies", "out"):
            (work / d).mkdir(parents=True, exist_ok=True)
        # the measured rheometer curve `mpsframe cross-params --curve` reads (shear rate [1/s], stress [Pa])
        (work / "rheometer.csv").write_text("".join(f"{g},{13.6 + 0.35 * g}\n" for g in (0.02, 0.1, 0.5, 2, 10, 50, 100)))


def _capture(fn, *args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = fn(*args)
    return rc, out.getvalue() + err.getvalue()


def _mpsframe(ctx, argv):
    from mpsframe.cli import main

    return _capture(main, argv)


def _last_time(path):
    import xarray as xr

    with xr.open_dataset(path) as ds:
        return float(ds.time.values[-1])


def _fit_times(args, path):
    """Snapshot times of a plot command scaled onto the tiny run (largest = its last frame)."""
    import json

    import xarray as xr

    from mpsframe.analysis.plotting import dam_break_time_factor

    with xr.open_dataset(path) as ds:
        last, config = float(ds.time.values[-1]), json.loads(ds.attrs["config"])
    args = list(args)
    for opt, end in (("--time", last), ("--T", last * (dam_break_time_factor(config) or math.nan))):
        if opt in args:
            k = args.index(opt) + 1
            n = next((j for j in range(k, len(args)) if args[j].startswith("--")), len(args)) - k
            vals = [float(v) for v in args[k:k + n]]
            args[k:k + n] = [f"{v * end / max(vals):.9g}" for v in vals]
    return args


def h_exempt(ctx, cmd):
    """Install lines: not run."""
    return 0, ""


def _run_output(args):
    """The file a documented ``mpsframe run`` writes (None: a restart appending to its file)."""
    if "--out" in args:
        return args[args.index("--out") + 1]
    if "--restart" in args:
        return None
    from mpsframe.config import load_config

    config = next((a for a in args[1:] if a.endswith((".yaml", ".yml"))), None)
    sets = [args[k + 1] for k, a in enumerate(args) if a == "--set"]
    return load_config(config, sets).output.path


def h_run(ctx, cmd):
    """``mpsframe run`` to t = 0.002 s (a restart: 0.002 s beyond the file's last frame).

    The pages share one scratch folder: a run whose file an earlier page wrote replaces it
    (``--overwrite``, as a reader of that page alone would not need); within a page, a
    second run into the same file must say ``--overwrite`` itself."""
    args = cmd.argv[1:]
    end = TINY_END
    if "--restart" in args:  # continue a bit beyond the file's last frame
        end = round(_last_time(ctx.work / args[args.index("--restart") + 1]) + TINY_END, 9)
    out = _run_output(args)
    extra = ["--overwrite"] if out is not None and ctx.written.get(out, cmd.file) != cmd.file else []
    rc, text = _mpsframe(ctx, args + extra + ["--set", f"time.end={end}", "--set", f"output.every={TINY_EVERY}", "-q"])
    if rc == 0 and out is not None:
        ctx.written[out] = cmd.file
    return rc, text


def _tiny_study(src: Path, dst: Path):
    """The study at a tiny size: the first value of each axis and of the explicit cases,
    t = 0.002 s; bases made absolute."""
    import yaml

    spec = yaml.safe_load(src.read_text())
    from mpsframe.plugins import get_registry

    def shrink(sec):
        if isinstance(sec.get("base"), str):
            sec["base"] = str((src.parent / sec["base"]).resolve())
        sec["set"] = {**(sec.get("set") or {}), "time.end": TINY_END, "output.every": TINY_EVERY}
        if sec.get("axes"):
            sec["axes"] = {k: ([get_registry().names(k.split(".")[0])[0]] if v == "registered" else list(v)[:1])
                           for k, v in sec["axes"].items()}
        if sec.get("cases"):
            sec["cases"] = sec["cases"][:1]

    shrink(spec)
    for sweep in spec.get("sweeps") or []:
        shrink(sweep)
    dst.parent.mkdir(parents=True, exist_ok=True)
    dst.write_text(yaml.safe_dump(spec, sort_keys=False))


def h_study(ctx, cmd):
    args = list(cmd.argv[1:])
    src = next(a for a in args[1:] if a.endswith((".yaml", ".yml")))
    tiny = ctx.work / "tiny_studies" / Path(src).name
    if not tiny.exists():
        _tiny_study(ROOT / src, tiny)
    args[args.index(src)] = str(tiny)
    if "--list" not in args and "--scheduler" not in args:
        if ctx.cluster is None:
            from distributed import LocalCluster

            ctx.cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None)
        args += ["--scheduler", ctx.cluster.scheduler_address, "--threads", "1"]
    return _mpsframe(ctx, args + ["-q"])


def h_validate(ctx, cmd):
    """Every case runs to t = 0.002 s, mostly too short for its metric: each row must show a
    completed run (pass, or a fail of a metric on too short a run), never a failed one."""
    args = cmd.argv[1:]
    if "--list" in args:
        return _mpsframe(ctx, args)
    from mpsframe.study import execute

    real = execute.run_case

    def tiny(task):
        raw = task["raw"]
        raw.setdefault("time", {}).update(end=TINY_END)
        raw.setdefault("output", {}).update(every=TINY_EVERY)
        return real(task)

    execute.run_case = tiny
    try:
        rc, out = _mpsframe(ctx, args)
    finally:
        execute.run_case = real
    from mpsframe.study.validation import CASES

    rows = [re.split(r"\s{2,}", l, maxsplit=6) for l in out.splitlines() if l.split()[:1] and l.split()[0] in
            {c.name for c in CASES}]
    assert len(rows) == len(CASES), out
    not_run = ("failed", "config_error", "error", "interrupted", "worker_died")
    assert not [r for r in rows if len(r) == 7 and r[6].startswith(not_run)], out  # every case's run completed
    return (0 if rc in (0, 1) else rc), out


def h_mpsframe(ctx, cmd):
    """Commands that read existing files (plot, animate, export, ...) or print: run as written
    (plot times scaled onto the tiny run)."""
    args = cmd.argv[1:]
    if args[0] == "plot":
        args = _fit_times(args, ctx.work / next(a for a in args[1:] if a.endswith(".nc")))
    return _mpsframe(ctx, args)


def h_open_channel(ctx, cmd):
    """``python -m mpsframe.analysis.open_channel``; a chart time beyond the tiny run is
    moved to its last frame."""
    from mpsframe.analysis.open_channel import main

    args = list(cmd.argv[3:])
    if args[0] == "plot":
        last = _last_time(ctx.work / args[1])
        for opt in ("--time", "--since"):
            if opt in args:
                k = args.index(opt) + 1
                args[k] = str(min(float(args[k]), last if opt == "--time" else 0.0))
    return _capture(main, args)


def h_log_law(ctx, cmd):
    """``python -m mpsframe.analysis.log_law`` on the tiny run (its time mean from t = 0)."""
    from mpsframe.analysis.log_law import main

    args = list(cmd.argv[3:])
    if "--since" in args:  # the tiny run ends at 0.002 s
        args[args.index("--since") + 1] = "0"
    return _capture(main, args)


def h_impact_report(ctx, cmd):
    """``python -m mpsframe.analysis.impact_report`` on the tiny runs (no impact yet: empty cells)."""
    from mpsframe.analysis.impact_report import main

    return _capture(main, list(cmd.argv[3:]))


def h_script_help(ctx, cmd):
    """A script (benchmarks/, docs/make_validation.py) is not run: its ``--help`` must work and
    list every option the documented command uses."""
    script = cmd.argv[1]
    if script not in ctx.help_text:
        def show():
            old = sys.argv
            sys.argv = [script, "--help"]
            sys.path.insert(0, str((ROOT / script).parent))
            try:
                runpy.run_path(str(ROOT / script), run_name="__main__")
            except SystemExit as exc:
                return exc.code or 0
            finally:
                sys.argv = old
                sys.path.pop(0)
            return 0

        ctx.help_text[script] = _capture(show)
    rc, text = ctx.help_text[script]
    missing = [a for a in cmd.argv[2:] if a.startswith("--") and a.split("=")[0] not in text]
    return (rc if not missing else 1), text + (f"\noptions not in --help: {missing}" if missing else "")


def h_pytest(ctx, cmd):
    """Test-suite lines are not run here: the paths must exist and the options be known;
    the whole suite must be run by the command CI runs (``.ci/run``)."""
    args = cmd.argv[3:] if cmd.argv[0] == "python" else cmd.argv[1:]
    paths = [a for a in args if not a.startswith("-")]
    bad = [a for a in args if a.startswith("-") and a not in ("-q", "--runslow", "-x")]
    bad += [a for a in paths if not list(ROOT.glob(a))]
    if not paths and " ".join(cmd.argv) not in (ROOT / ".ci" / "run").read_text():
        bad.append("the whole suite, but not as .ci/run runs it")
    return (1 if bad else 0), f"unknown: {bad}" if bad else ""


def h_mkdocs(ctx, cmd):
    """``mkdocs build --strict`` is run by test_mkdocs_build_strict."""
    ok = cmd.argv[1:] == ["build", "--strict"]
    return (0 if ok else 1), "" if ok else "only `mkdocs build --strict` is exercised (test_mkdocs_build_strict)"


def h_paraview(ctx, cmd):
    """ParaView is not run; the file it opens must have been written by the export before."""
    ok = (ctx.work / cmd.argv[1]).exists()
    return (0 if ok else 1), "" if ok else f"{cmd.argv[1]} not written by an earlier command"


def h_export_env(ctx, cmd):
    names = [a.split("=", 1)[0] for a in cmd.argv[1:]]
    ok = all(n in ALLOWED_ENV for n in names)
    return (0 if ok else 1), "" if ok else f"environment {names} not in ALLOWED_ENV"


#: command prefix -> handler; a token ending in "/" matches any argument starting with it
HANDLERS = [
    (("pip", "install"), h_exempt),
    (("mpsframe", "run"), h_run),
    (("mpsframe", "study"), h_study),
    (("mpsframe", "validate"), h_validate),
    *[(("mpsframe", sub), h_mpsframe) for sub in ("plot", "animate", "export", "study-plot", "runout", "cross-params",
                                                   "plugins", "schema", "compare")],
    (("python", "-m", "mpsframe.analysis.open_channel"), h_open_channel),
    (("python", "-m", "mpsframe.analysis.log_law"), h_log_law),
    (("python", "-m", "mpsframe.analysis.impact_report"), h_impact_report),
    (("python", "-m", "pytest"), h_pytest),
    (("pytest",), h_pytest),
    (("python", "benchmarks/"), h_script_help),
    (("python", "docs/make_validation.py"), h_script_help),
    (("mkdocs",), h_mkdocs),
    (("paraview",), h_paraview),
    (("export",), h_export_env),
]


def handler_for(argv):
    def match(prefix):
        return len(argv) >= len(prefix) and all(a.startswith(p) if p.endswith("/") else a == p
                                                for p, a in zip(prefix, argv))

    found = [(len(p), h) for p, h in HANDLERS if match(p)]
    return max(found, key=lambda x: x[0])[1] if found else None


def test_every_documented_command_runs(tmp_path, monkeypatch, request):
    """Each distinct command of README.md and docs/*.md, in document order, at a tiny size."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("HDF5_USE_FILE_LOCKING", "FALSE")
    ctx = Ctx(tmp_path)
    request.addfinalizer(lambda: ctx.cluster is not None and ctx.cluster.close())
    cmds = all_commands()
    assert len(cmds) > 50, "the extraction found too few commands"
    seen, failures, durations = set(), [], []
    for cmd in cmds:
        key = (tuple(cmd.argv), tuple(sorted(cmd.env.items())))
        if key in seen:
            continue
        seen.add(key)
        bad_env = set(cmd.env) - ALLOWED_ENV
        handler = handler_for(cmd.argv)
        if handler is None or bad_env:
            failures.append(f"{cmd}\n    no handler for this command in tests/test_docs.py" if handler is None
                            else f"{cmd}\n    environment {sorted(bad_env)} not in ALLOWED_ENV")
            continue
        t0 = time.perf_counter()
        try:
            rc, out = handler(ctx, cmd)
        except BaseException as exc:  # noqa: BLE001 - report every failing command, not only the first
            if isinstance(exc, KeyboardInterrupt):
                raise
            rc, out = 1, f"{type(exc).__name__}: {exc}"
        durations.append((time.perf_counter() - t0, str(cmd)[:120]))
        if rc != 0:
            failures.append(f"{cmd}\n    exit {rc}: " + "\n    ".join(out.strip().splitlines()[-6:]))
    print("slowest documented commands:", *(f"{t:6.1f} s  {c}" for t, c in sorted(durations)[-8:]), sep="\n")
    assert not failures, f"{len(failures)} documented command(s) failed:\n" + "\n".join(failures)
