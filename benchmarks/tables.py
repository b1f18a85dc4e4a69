#!/usr/bin/env python3
"""The headline tables of README.md and benchmarks/README.md, generated from committed result folders.

Every headline figure in the two documents sits between marked lines,

    <!-- tables.py: TABLE_ID -->
    ...generated text...
    <!-- /tables.py -->

and benchmarks/tables.json says what each TABLE_ID is: its kind (q1, q2, q3, failures, training,
demo) and the result sets it reads. A result set is a list of run folders (globs relative to the
repository), each holding the report.json codex-demo wrote (training.csv, candidates.json and
goal.json beside it are not read: report.json carries their figures). This program reads the
folders, computes every figure from the per-trial rates and counts they record, and rewrites the
text between the markers; with --check it rewrites nothing and fails, with a diff, when a document
differs from what the files give, so a figure edited by hand, or a result folder changed without
its table, fails the check.

The figures:
  - rates pooled over the seeds of a task, and over every task for the pooled row, weighted by
    trials (each run's rate times its trials, rounded, is its count), with Wilson score 95 %
    intervals (z = 1.96), the interval codex's evaluation writes;
  - the Analytical baseline's average: every kept candidate executed with zero residual over the
    test starts (report.json's analytic.average);
  - the oracle by stability (the paper's Q3 oracle): per run, the candidate with the highest grasp
    stability over the test starts, ties to the lower index; the oracle by success: the candidate
    first in codex's graded order (success, then held where the report records it, else grasp
    stability, then mean reward), ties to the lower index;
  - the policy with its chosen grasp (report.json's policy) and with every candidate in turn
    (policy_every_candidate);
  - Q2: a goal pose is valid when it passes the task's own function criterion (goal.function_valid,
    judged as evaluation judges a trial), one per run.

Python 3 standard library only.

    python3 benchmarks/tables.py            # rewrite the marked tables
    python3 benchmarks/tables.py --check    # fail (exit 1, with a diff) when a document differs
    python3 benchmarks/tables.py --list     # every table, its kind, and the folders it reads

--root DIR reads the manifest, the documents and the folders under DIR (default: the repository
this file is in); --manifest FILE and --doc FILE (repeatable) name others.
"""
import argparse
import difflib
import glob
import json
import math
import os
import re
import sys
import tempfile

Z_95 = 1.959963984540054
MARK_OPEN = re.compile(r"^<!-- tables\.py: ([A-Za-z0-9_\-]+) -->$")
MARK_CLOSE = "<!-- /tables.py -->"
DEFAULT_DOCS = ("README.md", "benchmarks/README.md")
KINDS = ("q1", "q2", "q3", "failures", "training", "demo")
FAILURE_REASONS = ("ik", "unreachable", "collision", "drop", "no_actuation", "goal")


class TableError(Exception):
    """A manifest, document or result folder that does not give a table, with what is wrong."""


# ---------------------------------------------------------------------------------------------
# Counting and intervals.


def wilson(k, n, z=Z_95):
    """Wilson score interval of k successes in n trials, as (low, high) in [0, 1]."""
    if n <= 0:
        raise TableError("wilson: no trials")
    if k < 0 or k > n:
        raise TableError("wilson: %d successes in %d trials" % (k, n))
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / den
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / den
    return max(0.0, centre - half), min(1.0, centre + half)


def percent(x):
    """A rate in [0, 1] as a whole percent, half away from zero (0.125 -> 13)."""
    return int(math.floor(100.0 * x + 0.5 + 1e-9))


def percent_1(x):
    """A rate in [0, 1] as a percent with one decimal, half away from zero."""
    return "%.1f" % (math.floor(1000.0 * x + 0.5 + 1e-9) / 10.0)


# From this many trials a rate is written with one decimal: its interval is narrower than a
# whole percent's rounding (4,500 trials at 1 % give [0.7, 1.2]).
DECIMALS_FROM_TRIALS = 500


class Count:
    """k of n trials."""

    def __init__(self, k=0, n=0):
        self.k = k
        self.n = n

    def __iadd__(self, other):
        self.k += other.k
        self.n += other.n
        return self

    def rate(self):
        return self.k / self.n

    def cell(self, with_counts=True):
        """'k / n = p % [lo, hi]' (or 'p % [lo, hi]'), one decimal from DECIMALS_FROM_TRIALS
        trials on; '—' when there are no trials."""
        if self.n == 0:
            return "—"
        lo, hi = wilson(self.k, self.n)
        if self.n >= DECIMALS_FROM_TRIALS:
            text = "%s %% [%s, %s]" % tuple(percent_1(x) for x in (self.rate(), lo, hi))
        else:
            text = "%d %% [%d, %d]" % (percent(self.rate()), percent(lo), percent(hi))
        return ("%d / %d = " % (self.k, self.n) + text) if with_counts else text


def count_of(summary, key, where):
    """The count behind summary[key] (a rate over summary['trials'] trials)."""
    if not isinstance(summary, dict) or "trials" not in summary:
        raise TableError("%s: no 'trials' in the summary" % where)
    n = summary["trials"]
    if key not in summary:
        raise TableError("%s: the summary has no '%s'" % (where, key))
    rate = summary[key]
    if not isinstance(n, int) or n <= 0 or not isinstance(rate, (int, float)) or not 0 <= rate <= 1:
        raise TableError("%s: '%s' = %r over %r trials is not a rate" % (where, key, rate, n))
    k = int(math.floor(rate * n + 0.5))
    if abs(k - rate * n) > 1e-6 * n:
        raise TableError("%s: '%s' = %r is not a whole number of %d trials" % (where, key, rate, n))
    return Count(k, n)


# ---------------------------------------------------------------------------------------------
# Runs.


class Run:
    """One result folder: its report.json and where it is."""

    def __init__(self, root, folder):
        self.folder = folder
        path = os.path.join(root, folder, "report.json")
        try:
            with open(path, encoding="utf-8") as f:
                self.report = json.load(f)
        except FileNotFoundError:
            raise TableError("%s: no report.json (a result folder holds codex-demo's report.json)"
                             % folder)
        except json.JSONDecodeError as e:
            raise TableError("%s/report.json is not JSON: %s" % (folder, e))
        for key in ("task", "seed"):
            if key not in self.report:
                raise TableError("%s/report.json has no '%s'" % (folder, key))
        self.task = self.report["task"]
        self.seed = self.report["seed"]
        self.robot = self.report.get("robot", "floating")

    def summary(self, path):
        """report.json's summary at a dotted path ('policy', 'analytic.average', ...)."""
        node = self.report
        for part in path.split("."):
            if not isinstance(node, dict) or part not in node:
                raise TableError("%s/report.json has no '%s'" % (self.folder, path))
            node = node[part]
        return node

    def per_candidate(self):
        cands = self.summary("analytic.per_candidate")
        if not isinstance(cands, list) or not cands:
            raise TableError("%s/report.json: analytic.per_candidate is empty" % self.folder)
        return cands

    def oracle_by_stability(self):
        cands = self.per_candidate()
        best = 0
        for c in range(1, len(cands)):
            if cands[c]["grasp_stability"] > cands[best]["grasp_stability"]:
                best = c
        return cands[best]

    def oracle_by_success(self):
        def key(s):
            held = s["held"] if "held" in s else s["grasp_stability"]
            return (s["success"], held, s.get("mean_reward", 0.0))

        cands = self.per_candidate()
        best = 0
        for c in range(1, len(cands)):
            if key(cands[c]) > key(cands[best]):
                best = c
        return cands[best]

    def method_summary(self, method):
        """The summary a method's figures come from in this run."""
        if method == "policy":
            return self.summary("policy")
        if method == "policy_every_candidate":
            return self.summary("policy_every_candidate")
        if method == "analytic_average":
            return self.summary("analytic.average")
        if method == "oracle_by_stability":
            return self.oracle_by_stability()
        if method == "oracle_by_success":
            return self.oracle_by_success()
        raise TableError("unknown method '%s' (policy, policy_every_candidate, analytic_average, "
                         "oracle_by_stability, oracle_by_success)" % method)


class ResultSet:
    """Named run folders, grouped by task in the order the manifest lists them."""

    def __init__(self, root, name, spec):
        self.name = name
        if not isinstance(spec, dict) or "runs" not in spec:
            raise TableError("set '%s': give 'runs', a list of folders or globs" % name)
        self.description = spec.get("description", "")
        # The commit the runs were made on, where the set states it (report.json does not record it).
        self.code_commit = spec.get("code_commit", "")
        folders = []
        for pattern in spec["runs"]:
            matches = sorted(glob.glob(os.path.join(root, pattern)))
            matches = [m for m in matches if os.path.isdir(m)]
            if not matches:
                raise TableError("set '%s': '%s' names no folder" % (name, pattern))
            for m in matches:
                rel = os.path.relpath(m, root)
                if rel not in folders:
                    folders.append(rel)
        self.runs = [Run(root, f) for f in folders]
        robot = spec.get("robot")
        if robot is not None:
            for r in self.runs:
                if r.robot != robot:
                    raise TableError("set '%s' is of the robot '%s', but %s ran on '%s'"
                                     % (name, robot, r.folder, r.robot))
        self.by_task = {}
        for r in self.runs:
            self.by_task.setdefault(r.task, []).append(r)
        for task, runs in self.by_task.items():
            seeds = [r.seed for r in runs]
            if len(set(seeds)) != len(seeds):
                raise TableError("set '%s' has task %s with seed %s twice (%s)" % (
                    name, task, [s for s in seeds if seeds.count(s) > 1][0],
                    ", ".join(r.folder for r in runs)))
            prints = {r.report.get("task_fingerprint") for r in runs}
            if len(prints) > 1:
                raise TableError("set '%s': the runs of %s were made on different task files "
                                 "(fingerprints %s)" % (name, task, ", ".join(sorted(map(str, prints)))))
            runs.sort(key=lambda r: r.seed)

    def tasks(self):
        return list(self.by_task.keys())


# ---------------------------------------------------------------------------------------------
# Tables.


def markdown_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def folders_line(sets):
    """Every folder the table reads, grouped by the folder that holds them."""
    groups = {}
    for s in sets:
        for r in s.runs:
            parent, name = os.path.split(r.folder)
            groups.setdefault(parent, [])
            if name not in groups[parent]:
                groups[parent].append(name)
    parts = ["`%s/`: %s" % (parent, ", ".join(sorted(names)))
             for parent, names in sorted(groups.items())]
    return "Result folders: " + "; ".join(parts) + "."


def pooled(runs, method, key):
    total = Count()
    for r in runs:
        total += count_of(r.method_summary(method), key, "%s (%s)" % (r.folder, method))
    return total


def seeds_text(runs):
    return ", ".join(str(r.seed) for r in runs)


def all_tasks(sets):
    tasks = []
    for s in sets:
        for t in s.tasks():
            if t not in tasks:
                tasks.append(t)
    return tasks


def columns_of(spec, sets_by_name, where):
    cols = spec.get("columns")
    if not isinstance(cols, list) or not cols:
        raise TableError("%s: give 'columns', each {label, set, method}" % where)
    # The columns as (label, set, method), and the sets they read in first-use order.
    out = []
    for c in cols:
        for key in ("label", "set", "method"):
            if key not in c:
                raise TableError("%s: a column has no '%s'" % (where, key))
        if c["set"] not in sets_by_name:
            raise TableError("%s: column '%s' reads the set '%s', which the manifest does not "
                             "define" % (where, c["label"], c["set"]))
        out.append((c["label"], sets_by_name[c["set"]], c["method"]))
    sets = []
    for _, s, _ in out:
        if s not in sets:
            sets.append(s)
    return out, sets


def table_rates(spec, sets_by_name, where, key):
    """Rows per task and a pooled row: one rate (key) per column, pooled over seeds."""
    cols, sets = columns_of(spec, sets_by_name, where)
    tasks = all_tasks(sets)
    header = ["task", "seeds"] + [label for label, _, _ in cols]
    rows = []
    totals = [Count() for _ in cols]
    for task in tasks:
        seeds = []
        for _, s, _ in cols:
            runs = s.by_task.get(task, [])
            if runs and seeds_text(runs) not in seeds:
                seeds.append(seeds_text(runs))
        row = [task, " / ".join(seeds)]
        for i, (_, s, method) in enumerate(cols):
            runs = s.by_task.get(task, [])
            if not runs:
                row.append("not run")
                continue
            c = pooled(runs, method, key)
            totals[i] += c
            row.append(c.cell(with_counts=spec.get("counts", True)))
        rows.append(row)
    if spec.get("pooled", True) and len(tasks) > 1:
        label = spec.get("pooled_label", "all %d tasks" % len(tasks))
        rows.append(["**%s**" % label, ""] +
                    ["**%s**" % t.cell(with_counts=spec.get("counts", True)) if t.n else "not run"
                     for t in totals])
    return markdown_table(header, rows), sets


def table_q1(spec, sets_by_name, where):
    lines, sets = table_rates(spec, sets_by_name, where, "success")
    return lines + ["", folders_line(sets)]


def table_q3(spec, sets_by_name, where):
    metric = spec.get("metric", "grasp_stability")
    if metric not in ("grasp_stability", "correct_actuation", "success", "held", "lifted"):
        raise TableError("%s: metric '%s' is not one of grasp_stability, correct_actuation, "
                         "success, held, lifted" % (where, metric))
    lines, sets = table_rates(spec, sets_by_name, where, metric)
    return lines + ["", folders_line(sets)]


def table_q2(spec, sets_by_name, where):
    cols, sets = columns_of(spec, sets_by_name, where)
    tasks = all_tasks(sets)
    header = ["task"]
    for label, _, _ in cols:
        header += ["%s valid" % label, "%s median aim error" % label]
    rows = []
    totals = [(Count(), []) for _ in cols]
    for task in tasks:
        row = [task]
        for i, (_, s, _) in enumerate(cols):
            runs = s.by_task.get(task, [])
            if not runs:
                row += ["not run", ""]
                continue
            c = Count()
            aims = []
            for r in runs:
                goal = r.summary("goal")
                if "function_valid" not in goal or "function_aim_deg" not in goal:
                    raise TableError("%s/report.json: the goal has no function_valid or "
                                     "function_aim_deg" % r.folder)
                c += Count(1 if goal["function_valid"] else 0, 1)
                aims.append(goal["function_aim_deg"])
            totals[i][0].__iadd__(c)
            totals[i][1].extend(aims)
            row += [c.cell(), "%.1f°" % median(aims)]
        rows.append(row)
    if len(tasks) > 1:
        row = ["**all %d tasks**" % len(tasks)]
        for c, aims in totals:
            row += (["**%s**" % c.cell(), "%.1f°" % median(aims)] if c.n else ["not run", ""])
        rows.append(row)
    return markdown_table(header, rows) + ["", folders_line(sets)]


def median(xs):
    s = sorted(xs)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def table_failures(spec, sets_by_name, where):
    if "set" not in spec or spec["set"] not in sets_by_name:
        raise TableError("%s: give 'set', a set the manifest defines" % where)
    s = sets_by_name[spec["set"]]
    method = spec.get("method", "policy")
    header = ["task", "trials", "succeeded"] + [r.replace("_", " ") for r in FAILURE_REASONS] + \
             ["other failure"]
    rows = []
    total = [0] * (3 + len(FAILURE_REASONS))
    for task in s.tasks():
        n = 0
        k = 0
        reasons = [0] * len(FAILURE_REASONS)
        for r in s.by_task[task]:
            summary = r.method_summary(method)
            c = count_of(summary, "success", r.folder)
            n += c.n
            k += c.k
            failures = summary.get("failures")
            if not isinstance(failures, dict):
                raise TableError("%s/report.json: %s has no failure reasons (runs before they were "
                                 "recorded cannot give this table)" % (r.folder, method))
            for i, reason in enumerate(FAILURE_REASONS):
                reasons[i] += int(failures.get(reason, 0))
        other = n - k - sum(reasons)
        if other < 0:
            raise TableError("set '%s', %s: more failure reasons than failed trials" % (s.name, task))
        values = [n, k] + reasons + [other]
        total = [a + b for a, b in zip(total, values)]
        rows.append([task] + [str(v) for v in values])
    if len(rows) > 1:
        rows.append(["**all %d tasks**" % len(rows)] + ["**%d**" % v for v in total])
    return markdown_table(header, rows) + ["", folders_line([s])]


def table_training(spec, sets_by_name, where):
    if "set" not in spec or spec["set"] not in sets_by_name:
        raise TableError("%s: give 'set', a set the manifest defines" % where)
    s = sets_by_name[spec["set"]]
    header = ["task", "seeds", "episodes per seed", "training minutes per seed", "episodes / s",
              "budget"]
    rows = []
    for task in s.tasks():
        runs = s.by_task[task]
        episodes = []
        seconds = []
        outcomes = []
        for r in runs:
            t = r.summary("training")
            episodes.append(int(t["episodes"]))
            seconds.append(float(t["seconds"]))
            budget = t.get("budget", {})
            outcomes.append(budget.get("outcome", "fixed") if isinstance(budget, dict) else "fixed")
        rate = sum(episodes) / sum(seconds) if sum(seconds) > 0 else 0.0
        rows.append([task, seeds_text(runs), " / ".join("{:,}".format(e) for e in episodes),
                     " / ".join("%.1f" % (x / 60.0) for x in seconds), "%.1f" % rate,
                     ", ".join(sorted(set(o.replace("_", " ") for o in outcomes)))])
    return markdown_table(header, rows) + ["", folders_line([s])]


def table_demo(spec, sets_by_name, where):
    """One sentence on one run: the policy and the best Analytical candidate over its test trials."""
    if "set" not in spec or spec["set"] not in sets_by_name:
        raise TableError("%s: give 'set', a set the manifest defines" % where)
    s = sets_by_name[spec["set"]]
    if len(s.runs) != 1:
        raise TableError("%s: a demo sentence reads one run; set '%s' has %d"
                         % (where, s.name, len(s.runs)))
    r = s.runs[0]
    policy = r.summary("policy")
    p = count_of(policy, "success", r.folder)
    oracle = r.oracle_by_success()
    o = count_of(oracle, "success", r.folder)
    a = count_of(r.summary("analytic.average"), "success", r.folder)
    budget = r.summary("training").get("episodes")
    per_start = policy.get("per_start")
    grasp = ("with a grasp per start (the first the arm reaches in the grasp choice's order, led "
             "by candidate %s; from %d starts it reaches none)"
             % (policy.get("chosen_candidate", "?"), per_start.get("unreachable_starts", 0))
             if isinstance(per_start, dict)
             else "on candidate %s" % policy.get("chosen_candidate", "?"))
    code = " at code %s" % s.code_commit if s.code_commit else ""
    analytic = r.summary("analytic")
    per_start_analytic = ""
    if isinstance(analytic.get("per_start"), dict):
        c = count_of(analytic["per_start"], "success", r.folder)
        per_start_analytic = ", with a grasp per start in %d of %d (%s)" % (
            c.k, c.n, c.cell(with_counts=False))
    text = ("In the committed demo run (`%s`: %s%s, seed %s, the %s, %s training episodes), the "
            "trained policy, %s, succeeds in %d of %d test trials (%s); the best Analytical "
            "candidate in %d of %d (%s)%s, and the Analytical candidates on average in %s."
            % (r.folder, r.task, code, r.seed,
               "simulated Panda" if r.robot == "panda" else r.robot + " hand",
               "{:,}".format(budget), grasp, p.k, p.n, p.cell(with_counts=False), o.k, o.n,
               o.cell(with_counts=False), per_start_analytic, a.cell(with_counts=False)))
    return [text]


BUILDERS = {"q1": table_q1, "q2": table_q2, "q3": table_q3, "failures": table_failures,
            "training": table_training, "demo": table_demo}


# ---------------------------------------------------------------------------------------------
# Manifest and documents.


def load_manifest(root, path):
    try:
        with open(path, encoding="utf-8") as f:
            manifest = json.load(f)
    except FileNotFoundError:
        raise TableError("no manifest at %s" % path)
    except json.JSONDecodeError as e:
        raise TableError("%s is not JSON: %s" % (path, e))
    if not isinstance(manifest.get("sets"), dict) or not isinstance(manifest.get("tables"), dict):
        raise TableError("%s: give 'sets' and 'tables', both objects" % path)
    sets = {name: ResultSet(root, name, spec) for name, spec in manifest["sets"].items()}
    for tid, spec in manifest["tables"].items():
        if spec.get("kind") not in KINDS:
            raise TableError("table '%s': kind %r is not one of %s" % (tid, spec.get("kind"),
                                                                      ", ".join(KINDS)))
    return manifest, sets


def generate(table_id, manifest, sets):
    if table_id not in manifest["tables"]:
        raise TableError("a document marks the table '%s', which benchmarks/tables.json does not "
                         "define" % table_id)
    spec = manifest["tables"][table_id]
    return BUILDERS[spec["kind"]](spec, sets, "table '%s'" % table_id)


def rewrite(text, doc_name, manifest, sets, seen):
    """The document with every marked block regenerated."""
    lines = text.split("\n")
    out = []
    i = 0
    while i < len(lines):
        m = MARK_OPEN.match(lines[i])
        if not m:
            if lines[i].strip() == MARK_CLOSE:
                raise TableError("%s:%d: a closing marker with no opening one" % (doc_name, i + 1))
            out.append(lines[i])
            i += 1
            continue
        table_id = m.group(1)
        j = i + 1
        while j < len(lines) and lines[j].strip() != MARK_CLOSE:
            if MARK_OPEN.match(lines[j]):
                raise TableError("%s:%d: the table '%s' opened on line %d is not closed"
                                 % (doc_name, j + 1, table_id, i + 1))
            j += 1
        if j == len(lines):
            raise TableError("%s:%d: the table '%s' is not closed (%s)"
                             % (doc_name, i + 1, table_id, MARK_CLOSE))
        seen.append(table_id)
        out.append(lines[i])
        out += generate(table_id, manifest, sets)
        out.append(MARK_CLOSE)
        i = j + 1
    return "\n".join(out)


def write_atomic(path, text):
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tables.", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, os.stat(path).st_mode & 0o777)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def main(argv=None):
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(
        description="Generate the headline tables of README.md and benchmarks/README.md from "
                    "committed result folders (see benchmarks/tables.json).")
    parser.add_argument("--root", default=here, help="the repository (default: %(default)s)")
    parser.add_argument("--manifest", help="the table definitions (default: ROOT/benchmarks/tables.json)")
    parser.add_argument("--doc", action="append", help="a document with marked tables "
                        "(repeatable; default: README.md and benchmarks/README.md under ROOT)")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true",
                      help="rewrite nothing; exit 1 with a diff when a document differs")
    mode.add_argument("--list", action="store_true", help="print every table and its folders")
    args = parser.parse_args(argv)
    root = os.path.abspath(args.root)
    manifest_path = args.manifest or os.path.join(root, "benchmarks", "tables.json")
    docs = args.doc or [os.path.join(root, d) for d in DEFAULT_DOCS]
    try:
        manifest, sets = load_manifest(root, manifest_path)
        if args.list:
            for tid, spec in manifest["tables"].items():
                print("%s (%s)" % (tid, spec["kind"]))
            for name, s in sets.items():
                print("set %s: %d runs, %s" % (name, len(s.runs), ", ".join(s.tasks())))
                for r in s.runs:
                    print("  " + r.folder)
            return 0
        seen = []
        differs = False
        for doc in docs:
            try:
                with open(doc, encoding="utf-8") as f:
                    text = f.read()
            except FileNotFoundError:
                raise TableError("no document at %s" % doc)
            name = os.path.relpath(doc, root)
            new = rewrite(text, name, manifest, sets, seen)
            if new == text:
                continue
            if args.check:
                differs = True
                sys.stdout.writelines(difflib.unified_diff(
                    text.splitlines(True), new.splitlines(True), name + " (as committed)",
                    name + " (from the result files)"))
            else:
                write_atomic(doc, new)
                print("tables.py: rewrote %s" % name)
        missing = [t for t in manifest["tables"] if t not in seen]
        if missing:
            raise TableError("benchmarks/tables.json defines tables no document marks: %s"
                             % ", ".join(missing))
        twice = sorted({t for t in seen if seen.count(t) > 1})
        if twice:
            raise TableError("tables marked more than once: %s" % ", ".join(twice))
        if differs:
            print("tables.py --check: a marked table differs from what the committed result files "
                  "give (above); run python3 benchmarks/tables.py to regenerate it, and never edit "
                  "a marked figure by hand", file=sys.stderr)
            return 1
        if args.check:
            print("tables.py --check: %d tables match the committed result files" % len(seen))
        return 0
    except TableError as e:
        print("tables.py: %s" % e, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
