#!/usr/bin/env python3
"""benchmarks/tables.py: the committed documents match the committed result files, a figure edited by
hand or a result changed without its table fails the check, the rates, intervals and oracles are
the closed-form ones, and bad manifests, documents and folders are refused with what is wrong.

    python3 tests/documents/tables_test.py [-v]
"""
import contextlib
import io
import json
import math
import os
import shutil
import sys
import tempfile
import unittest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "benchmarks"))
import tables  # noqa: E402


def run(argv):
    """tables.main(argv) with its output captured: (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = tables.main(argv)
    return code, out.getvalue(), err.getvalue()


def summary(trials, success, stability, actuation=None, reward=0.0, failures=None, held=None):
    s = {"trials": trials, "success": success, "grasp_stability": stability,
         "correct_actuation": success if actuation is None else actuation, "mean_reward": reward}
    if failures is not None:
        s["failures"] = failures
    if held is not None:
        s["held"] = held
    return s


def report(task, seed, policy_success, per_candidate, robot="panda", fingerprint="f00d",
           goal_valid=True, aim_deg=1.0):
    n = per_candidate[0]["trials"]
    total = n * len(per_candidate)
    average = summary(total, sum(c["success"] * c["trials"] for c in per_candidate) / total,
                      sum(c["grasp_stability"] * c["trials"] for c in per_candidate) / total,
                      failures={"ik": 0, "drop": 0})
    failed = int(round((1 - policy_success) * 50))
    return {
        "task": task, "seed": seed, "robot": robot, "task_fingerprint": fingerprint,
        "policy": dict(summary(50, policy_success, 1.0,
                               failures={"ik": failed // 2, "drop": failed - failed // 2}),
                       chosen_candidate=0),
        "policy_every_candidate": summary(50, policy_success / 2, 0.5),
        "analytic": {"average": average, "oracle": per_candidate[0], "per_candidate": per_candidate},
        "goal": {"function_valid": goal_valid, "function_aim_deg": aim_deg},
        "training": {"episodes": 6000, "seconds": 600.0, "budget": {"outcome": "planned"}},
    }


class Wilson(unittest.TestCase):
    def test_closed_forms_at_the_ends(self):
        z = tables.Z_95
        for n in (1, 10, 50, 900):
            lo, hi = tables.wilson(0, n)
            self.assertAlmostEqual(lo, 0.0, places=15)
            self.assertAlmostEqual(hi, z * z / (n + z * z), places=12)
            lo, hi = tables.wilson(n, n)
            self.assertAlmostEqual(lo, n / (n + z * z), places=12)
            self.assertAlmostEqual(hi, 1.0, places=12)

    def test_symmetric_under_success_and_failure_swapped(self):
        for k, n in ((3, 50), (17, 150), (41, 4500)):
            lo, hi = tables.wilson(k, n)
            lo2, hi2 = tables.wilson(n - k, n)
            self.assertAlmostEqual(lo, 1 - hi2, places=12)
            self.assertAlmostEqual(hi, 1 - lo2, places=12)

    def test_matches_what_codex_evaluation_wrote(self):
        # codex's evaluation writes its Wilson interval beside each rate in report.json.
        path = os.path.join(REPO, "benchmarks/results/2026-12-20/session18/pump_soap_panda_s3/report.json")
        with open(path) as f:
            policy = json.load(f)["policy"]
        k = round(policy["success"] * policy["trials"])
        lo, hi = tables.wilson(k, policy["trials"])
        self.assertAlmostEqual(lo, policy["intervals"]["success"][0], places=12)
        self.assertAlmostEqual(hi, policy["intervals"]["success"][1], places=12)

    def test_refuses_impossible_counts(self):
        for k, n in ((1, 0), (-1, 5), (6, 5)):
            with self.assertRaises(tables.TableError):
                tables.wilson(k, n)

    def test_cells(self):
        self.assertEqual(tables.Count(39, 50).cell(), "39 / 50 = 78 % [65, 87]")
        self.assertEqual(tables.Count(41, 4500).cell(with_counts=False), "0.9 % [0.7, 1.2]")
        self.assertEqual(tables.Count().cell(), "—")
        self.assertEqual(tables.percent(0.125), 13)


class Oracles(unittest.TestCase):
    def run_of(self, per_candidate):
        r = tables.Run.__new__(tables.Run)
        r.folder = "x"
        r.report = {"analytic": {"per_candidate": per_candidate}}
        return r

    def test_by_stability_takes_the_most_stable_and_the_lower_index_on_a_tie(self):
        cands = [summary(50, 0.4, 0.5), summary(50, 0.0, 0.9), summary(50, 0.2, 0.9)]
        self.assertIs(self.run_of(cands).oracle_by_stability(), cands[1])

    def test_by_success_then_held_then_reward(self):
        cands = [summary(50, 0.1, 1.0, held=0.2), summary(50, 0.1, 0.5, held=0.6),
                 summary(50, 0.0, 1.0, held=1.0)]
        self.assertIs(self.run_of(cands).oracle_by_success(), cands[1])
        ties = [summary(50, 0.0, 0.5, reward=0.1), summary(50, 0.0, 0.5, reward=0.3),
                summary(50, 0.0, 0.5, reward=0.3)]
        self.assertIs(self.run_of(ties).oracle_by_success(), ties[1])


class Fixture(unittest.TestCase):
    """A repository of its own: two tasks, two seeds, a manifest and a document."""

    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="codex_tables_test_")
        self.addCleanup(shutil.rmtree, self.root)
        cands = [summary(50, 0.2, 0.6), summary(50, 0.0, 0.8)]
        self.write_run("results/a_s1", report("a", 1, 0.9, cands))
        self.write_run("results/a_s2", report("a", 2, 0.7, cands))
        self.write_run("results/b_s1", report("b", 1, 0.1, cands, goal_valid=False, aim_deg=30))
        self.manifest = {
            "sets": {"dev": {"robot": "panda", "runs": ["results/a_s*", "results/b_s1"]},
                     "one": {"runs": ["results/b_s1"]}},
            "tables": {
                "q1": {"kind": "q1", "columns": [
                    {"label": "policy", "set": "dev", "method": "policy"},
                    {"label": "Analytical", "set": "dev", "method": "analytic_average"}]},
                "q3": {"kind": "q3", "metric": "grasp_stability", "counts": False, "columns": [
                    {"label": "oracle by stability", "set": "dev", "method": "oracle_by_stability"},
                    {"label": "oracle by success", "set": "dev", "method": "oracle_by_success"}]},
                "q2": {"kind": "q2", "columns": [{"label": "CEM", "set": "dev", "method": "goal"}]},
                "failures": {"kind": "failures", "set": "dev"},
                "training": {"kind": "training", "set": "dev"},
                "demo": {"kind": "demo", "set": "one"},
            },
        }
        self.write_manifest()
        self.doc = os.path.join(self.root, "doc.md")
        with open(self.doc, "w") as f:
            f.write("# A document\n\n" + "".join(
                "Text before.\n<!-- tables.py: %s -->\nstale\n<!-- /tables.py -->\nText after.\n\n"
                % t for t in self.manifest["tables"]))

    def write_run(self, folder, rep):
        os.makedirs(os.path.join(self.root, folder), exist_ok=True)
        with open(os.path.join(self.root, folder, "report.json"), "w") as f:
            json.dump(rep, f)

    def write_manifest(self):
        self.manifest_path = os.path.join(self.root, "tables.json")
        with open(self.manifest_path, "w") as f:
            json.dump(self.manifest, f)

    def args(self, *extra):
        return ["--root", self.root, "--manifest", self.manifest_path, "--doc", self.doc] + list(extra)

    def text(self):
        with open(self.doc) as f:
            return f.read()


class Regeneration(Fixture):
    def test_writes_the_figures_the_files_give_and_then_checks_clean(self):
        self.assertEqual(run(self.args("--check"))[0], 1)  # "stale" is not what the files give
        self.assertEqual(run(self.args())[0], 0)
        text = self.text()
        # a: 45 + 35 of 100; b: 5 of 50; pooled 85 of 150.
        self.assertIn("| a | 1, 2 | 80 / 100 = 80 % [71, 87] |", text)
        self.assertIn("| **all 2 tasks** |  | **85 / 150 = 57 % [49, 64]** |", text)
        # Analytical: candidate 0 succeeds in 10 of 50 per run, candidate 1 never: 30 of 300.
        self.assertIn("**30 / 300 = 10 % [7, 14]**", text)
        # Oracle by stability is candidate 1 (0.8), by success candidate 0 (0.2).
        self.assertIn("| a | 1, 2 | 80 % [71, 87] | 60 % [50, 69] |", text)
        self.assertIn("| b | 0 / 1 = 0 % [0, 79] | 30.0° |", text)
        self.assertIn("Text before.\n<!-- tables.py: q1 -->\n| task |", text)
        self.assertIn("seed 1", text)
        self.assertEqual(run(self.args("--check"))[0], 0)
        self.assertEqual(run(self.args())[1], "")  # nothing to rewrite

    def test_the_demo_sentence_names_a_grasp_per_start_when_the_run_chose_one(self):
        run(self.args())
        self.assertIn("on candidate 0, succeeds in 5 of 50", self.text())
        rep = report("b", 1, 0.1, [summary(50, 0.2, 0.6), summary(50, 0.0, 0.8)])
        rep["policy"]["per_start"] = {"unreachable_starts": 3}
        rep["analytic"]["per_start"] = summary(50, 0.3, 0.5)
        self.write_run("results/b_s1", rep)
        run(self.args())
        text = self.text()
        self.assertIn("with a grasp per start (the first the arm reaches in the grasp choice's "
                      "order, led by candidate 0; from 3 starts it reaches none), succeeds in 5 "
                      "of 50", text)
        self.assertIn("with a grasp per start in 15 of 50 (30 % [19, 44])", text)

    def test_a_figure_edited_by_hand_fails_the_check(self):
        run(self.args())
        text = self.text()
        with open(self.doc, "w") as f:
            f.write(text.replace("80 / 100 = 80 % [71, 87]", "90 / 100 = 90 % [83, 94]"))
        code, out, err = run(self.args("--check"))
        self.assertEqual(code, 1)
        self.assertIn("-| a | 1, 2 | 90 / 100", out)
        self.assertIn("+| a | 1, 2 | 80 / 100", out)
        self.assertIn("never edit a marked figure by hand", err)

    def test_text_outside_the_markers_is_the_author_s(self):
        run(self.args())
        with open(self.doc, "a") as f:
            f.write("A figure outside a table: 99 %.\n")
        self.assertEqual(run(self.args("--check"))[0], 0)

    def test_a_changed_result_without_its_table_fails_the_check(self):
        run(self.args())
        self.write_run("results/b_s1", report("b", 1, 0.3, [summary(50, 0.2, 0.6),
                                                           summary(50, 0.0, 0.8)]))
        self.assertEqual(run(self.args("--check"))[0], 1)

    def test_the_committed_documents_match_the_committed_results(self):
        code, out, err = run(["--root", REPO, "--check"])
        self.assertEqual(code, 0, out + err)


class BadInput(Fixture):
    def assert_refused(self, *needles):
        code, out, err = run(self.args("--check"))
        self.assertEqual(code, 2, out + err)
        for needle in needles:
            self.assertIn(needle, err)

    def test_a_folder_that_is_not_there(self):
        self.manifest["sets"]["dev"]["runs"].append("results/c_s*")
        self.write_manifest()
        self.assert_refused("set 'dev'", "'results/c_s*' names no folder")

    def test_a_folder_without_a_report(self):
        os.makedirs(os.path.join(self.root, "results/c_s1"))
        self.manifest["sets"]["dev"]["runs"].append("results/c_s1")
        self.write_manifest()
        self.assert_refused("results/c_s1: no report.json")

    def test_a_report_that_is_not_json(self):
        with open(os.path.join(self.root, "results/b_s1/report.json"), "w") as f:
            f.write("{")
        self.assert_refused("results/b_s1/report.json is not JSON")

    def test_the_same_seed_twice(self):
        self.write_run("results/a_again", report("a", 1, 0.5, [summary(50, 0.2, 0.6)]))
        self.manifest["sets"]["dev"]["runs"].append("results/a_again")
        self.write_manifest()
        self.assert_refused("task a with seed 1 twice")

    def test_runs_of_one_task_on_different_task_files(self):
        self.write_run("results/a_s2", report("a", 2, 0.7, [summary(50, 0.2, 0.6)],
                                              fingerprint="beef"))
        self.assert_refused("the runs of a were made on different task files")

    def test_a_run_on_another_robot(self):
        self.write_run("results/a_s2", report("a", 2, 0.7, [summary(50, 0.2, 0.6)],
                                              robot="floating"))
        self.assert_refused("set 'dev' is of the robot 'panda'", "results/a_s2 ran on 'floating'")

    def test_a_rate_that_is_not_a_whole_number_of_trials(self):
        self.write_run("results/b_s1", report("b", 1, 0.111, [summary(50, 0.2, 0.6)]))
        self.assert_refused("'success' = 0.111 is not a whole number of 50 trials")

    def test_an_unknown_table_or_kind(self):
        with open(self.doc, "a") as f:
            f.write("<!-- tables.py: q9 -->\n<!-- /tables.py -->\n")
        self.assert_refused("marks the table 'q9', which benchmarks/tables.json does not define")
        self.manifest["tables"]["q1"]["kind"] = "q7"
        self.write_manifest()
        self.assert_refused("table 'q1': kind 'q7' is not one of")

    def test_an_unclosed_or_stray_marker(self):
        with open(self.doc, "a") as f:
            f.write("<!-- tables.py: q1 -->\nno end\n")
        self.assert_refused("the table 'q1' is not closed")
        with open(self.doc, "w") as f:
            f.write("<!-- /tables.py -->\n")
        self.assert_refused("doc.md:1: a closing marker with no opening one")

    def test_a_table_no_document_marks(self):
        self.manifest["tables"]["extra"] = {"kind": "training", "set": "dev"}
        self.write_manifest()
        self.assert_refused("defines tables no document marks: extra")

    def test_a_column_of_a_set_not_defined(self):
        self.manifest["tables"]["q1"]["columns"][0]["set"] = "nope"
        self.write_manifest()
        self.assert_refused("column 'policy' reads the set 'nope'")

    def test_refused_input_changes_no_document(self):
        run(self.args())
        before = self.text()
        self.write_run("results/b_s1", report("b", 1, 0.111, [summary(50, 0.2, 0.6)]))
        self.assertEqual(run(self.args())[0], 2)
        self.assertEqual(self.text(), before)


if __name__ == "__main__":
    unittest.main()
