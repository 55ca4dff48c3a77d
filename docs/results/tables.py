#!/usr/bin/env python3
"""Fills the generated blocks of docs/results.md from the CSV output of `reckon-gateway analyze`.

Usage: tables.py CSV_DIR RESULTS_MD COMMIT

CSV_DIR holds what docs/results/generate.sh writes: oursim-<condition>-seed<S>.csv (analyze
--all-experiments --format csv, one file per seed) and indsim-<condition>.csv (analyze --dataset
tests/data/indsim --format csv). Every block of RESULTS_MD between `<!-- generated:NAME -->` and
`<!-- /generated:NAME -->` is replaced; the text outside the blocks is left as it is. Only the
Python standard library is used.

Every figure is a mean over the runs (one run = one course of one seed) of a split, computed here
from the per-run rows; the means analyze prints itself are not used, so that tuning and validation
seeds stay apart.
"""

import csv
import datetime
import math
import os
import re
import sys

# The split (issue 14): parameters may be chosen on the tuning seeds only.
OURSIM = {"tuning": [1, 2], "validation": [3, 4, 5, 6, 7, 8]}
INDSIM = {"tuning": [1, 2], "validation": [3, 4]}
DEFAULT = "tilt"  # the board's default estimator (docs/orientation.md)
EXPERIMENTS = ["line-4", "line-16", "line-28", "triangle-4", "triangle-16", "triangle-28",
               "square-4", "square-16", "square-28", "spiral", "squares"]

# Copied from the thesis (C. Rodrigues, 2021): table 20 (displacement %) and table 21 (turn %),
# means over its real runs; `reckon` is ours and not in the thesis.
THESIS_OVERALL = {
    "davenport": (4.96, 7.95), "famc": (22.11, 35.22), "flae": (5.02, 7.96), "oleq": (4.65, 7.99),
    "quest": (22.55, 30.34), "saam": (4.12, 6.93), "tilt": (4.12, 6.93), "madgwick": (8.35, 10.42),
    "complementary": (10.28, 13.44), "roleq": (4.92, 7.92), "ekf": (6.71, 9.27), "mahony": (3.72, 6.97),
    "aqua": (18.51, 26.54), "fourati": (36.14, 48.16), "angular-rate": (23.53, 39.64),
}
# Tables 8-18: per experiment, the best displacement % (its algorithm), Mahony's and Madgwick's.
THESIS_PER_EXPERIMENT = {
    "line-4": ("3.24 (oleq)", "6.21", "18.57"), "line-16": ("2.69 (famc)", "3.01", "3.05"),
    "line-28": ("1.80 (famc)", "1.88", "1.96"), "triangle-4": ("7.50 (mahony)", "7.50", "16.15"),
    "triangle-16": ("3.74 (mahony)", "3.74", "14.32"), "triangle-28": ("3.48 (saam, tilt)", "3.49", "18.55"),
    "square-4": ("3.34 (mahony)", "3.34", "6.40"), "square-16": ("3.02 (madgwick, mahony)", "3.02", "3.02"),
    "square-28": ("2.65 (mahony)", "2.65", "3.60"), "spiral": ("1.78 (davenport)", "1.90", "1.85"),
    "squares": ("4.13 (saam, tilt)", "4.17", "4.42"),
}


def number(text):
    return float(text) if text not in ("", None) else math.nan


def read_runs(path):
    """The per-run rows of one analyze CSV (mean rows and repeated headers skipped)."""
    runs = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["nav"] == "nav" or row["experiment"] == "mean" or row["length_m"] == "":
                continue
            runs.append(row)
    return runs


def load(csv_dir):
    """data[(simulator, condition)] = list of runs, each with an integer `seed`."""
    data = {}
    for name in sorted(os.listdir(csv_dir)):
        m = re.fullmatch(r"oursim-([a-z-]+)-seed(\d+)\.csv", name)
        if m:
            for r in read_runs(os.path.join(csv_dir, name)):
                r["seed"] = int(m.group(2))
                data.setdefault(("oursim", m.group(1)), []).append(r)
            continue
        m = re.fullmatch(r"indsim-([a-z-]+)\.csv", name)
        if m:
            for r in read_runs(os.path.join(csv_dir, name)):
                r["seed"] = int(r["seed"])
                data.setdefault(("indsim", m.group(1)), []).append(r)
    return data


def mean(values):
    values = list(values)
    return sum(values) / len(values) if values else math.nan


class Figures:
    """The split's means for one (pipeline, algorithm) over the runs given."""

    def __init__(self, runs):
        self.runs = runs
        self.n = len(runs)
        self.displacement = mean(number(r["displacement_pct"]) for r in runs)
        self.turn = mean(number(r["turn_pct"]) for r in runs)
        self.final = mean(number(r["final_pct"]) for r in runs)
        matched = [r for r in runs if r["legs_matched"] == "true"]
        self.legs_unmatched = self.n - len(matched)
        self.leg = mean(number(r["leg_error_pct"]) for r in matched)
        self.worst_leg = max((number(r["worst_leg_error_pct"]) for r in matched), default=math.nan,
                             key=lambda v: math.inf if math.isnan(v) else v)
        self.corner_misses = sum(1 for r in runs if r["corners_match"] != "true")
        # worst experiment: the largest seed-mean displacement of one course (as docs/accuracy.md)
        by_experiment = {}
        for r in runs:
            by_experiment.setdefault(r["experiment"], []).append(number(r["displacement_pct"]))
        self.worst_experiment = max((mean(v) for v in by_experiment.values()), default=math.nan,
                                    key=lambda v: math.inf if math.isnan(v) else v)


def select(runs, nav, algorithm=None, seeds=None, experiment=None):
    return [r for r in runs if r["nav"] == nav and (algorithm is None or r["algorithm"] == algorithm)
            and (seeds is None or r["seed"] in seeds) and (experiment is None or r["experiment"] == experiment)]


def name_cell(algorithm):
    return f"**{algorithm}** (default)" if algorithm == DEFAULT else algorithm


def pct(v):
    if isinstance(v, float) and math.isnan(v):
        return "nan"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return f"{v:.2f}"


def leg_cell(f):
    if f.legs_unmatched == f.n:
        return "–"
    text = pct(f.leg)
    return text + (f" ({f.legs_unmatched} unm.)" if f.legs_unmatched else "")


def worst_leg_cell(f):
    return "–" if f.legs_unmatched == f.n else pct(f.worst_leg)


def groups_of(runs):
    """Estimators whose every run has the same figures give one track: one row for them.

    Returns {algorithm: label} and the groups' representatives (the default if it is in the group)."""
    signature = {}
    for r in runs:
        signature.setdefault(r["algorithm"], []).append(
            ((r["nav"], r["seed"], r["experiment"]),
             *(round(number(r[k]), 4) for k in ("displacement_pct", "turn_pct", "final_pct"))))
    by_signature = {}
    for a, sig in signature.items():
        by_signature.setdefault(tuple(sorted(sig)), []).append(a)
    label, representative = {}, {}
    for members in by_signature.values():
        members.sort(key=lambda a: (a != DEFAULT, a))
        text = name_cell(members[0]) + ("" if len(members) == 1 else " = " + " = ".join(members[1:]))
        for a in members:
            label[a] = text
        representative[text] = members[0]
    return label, representative


def mean_run_rank(runs, label, seeds):
    """analyze's own order within each run (the CSV's rank: rows whose corners match the course first,
    by displacement; the others after them, by final error), identical tracks counted once, averaged
    over the runs of the seeds given: {label: mean position}."""
    per_run = {}
    for r in runs:
        if r["seed"] in seeds:
            per_run.setdefault((r["nav"], r["seed"], r["experiment"]), []).append((int(r["rank"]), r["algorithm"]))
    positions = {}
    for rows in per_run.values():
        order = []
        for _, a in sorted(rows):
            if label[a] not in order:
                order.append(label[a])
        for i, l in enumerate(order, 1):
            positions.setdefault(l, []).append(i)
    return {l: mean(p) for l, p in positions.items()}


def algorithms_of(runs):
    return sorted({r["algorithm"] for r in runs})


def split_seeds(simulator):
    return OURSIM if simulator == "oursim" else INDSIM


def seeds_text(seeds):
    return f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) and len(seeds) > 1 else ",".join(map(str, seeds))


def thesis_cells(lab):
    """The thesis's table 20 and 21 figures of a row's estimators (a range for a group)."""
    members = [m.replace("**", "").replace(" (default)", "") for m in lab.split(" = ")]
    cells = []
    for k in (0, 1):
        values = [THESIS_OVERALL[m][k] for m in members if m in THESIS_OVERALL]
        if not values:
            cells.append("n/a")
        elif len(values) == 1:
            cells.append(f"{values[0]:.2f}")
        else:
            cells.append(f"{min(values):.2f}-{max(values):.2f}")
    return cells


def corner_note(rows):
    notes = [f"{lab.split(' = ')[0].replace('**', '').replace(' (default)', '')} {f['tuning'].corner_misses}/{f['tuning'].n} T, "
             f"{f['validation'].corner_misses}/{f['validation'].n} V"
             for lab, f in rows if f["tuning"].corner_misses or f["validation"].corner_misses]
    if not notes:
        return ""
    return ("\n\n† the track's RDP corners did not match the course's in some runs (runs missed of the split's "
            "runs): " + "; ".join(notes) + ".")


def ranked_rows(runs, nav, split):
    """[(label, {split: Figures}, {split: mean run rank})], in the order of the validation runs' mean rank."""
    runs = [r for r in runs if r["nav"] == nav]
    label, representative = groups_of(runs)
    ranks = {s: mean_run_rank(runs, label, seeds) for s, seeds in split.items()}
    rows = []
    for lab, a in representative.items():
        rows.append((lab, {s: Figures(select(runs, nav, a, seeds)) for s, seeds in split.items()},
                     {s: ranks[s][lab] for s in split}))
    rows.sort(key=lambda x: (x[2]["validation"], x[2]["tuning"], x[0]))
    return rows


def overall_table(runs, simulator, nav, with_thesis):
    """One row per track (identical estimators together), tuning and validation side by side."""
    split = split_seeds(simulator)
    rows = ranked_rows(runs, nav, split)
    t, v = seeds_text(split["tuning"]), seeds_text(split["validation"])
    cols = ["displacement", "turn", "final", "leg", "worst leg", "worst exp.", "mean rank"]
    head = ["algorithm"]
    if with_thesis:
        head += ["thesis: displacement (table 20)", "thesis: turn (table 21)"]
    head += [f"**T** seeds {t}: {cols[0]}"] + cols[1:] + [f"**V** seeds {v}: {cols[0]}"] + cols[1:]
    out = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for lab, f, rank in rows:
        missed = f["tuning"].corner_misses or f["validation"].corner_misses
        cells = [lab + (" †" if missed else "")]
        if with_thesis:
            cells += thesis_cells(lab)
        for s in ("tuning", "validation"):
            x = f[s]
            cells += [pct(x.displacement), pct(x.turn), pct(x.final), leg_cell(x), worst_leg_cell(x),
                      pct(x.worst_experiment), f"{rank[s]:.1f}"]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + corner_note([(lab, f) for lab, f, _ in rows])


def summary_table(data):
    """strapdown, magnetometer only: every estimator on both simulators, both splits."""
    ours, ind = data[("oursim", "mag")], data[("indsim", "mag")]
    label, representative = groups_of([dict(r, seed=(sim, r["seed"])) for sim, rs in (("o", ours), ("i", ind))
                                       for r in rs if r["nav"] == "strapdown"])
    groups = [("our simulator", ours, OURSIM), ("indsim", ind, INDSIM)]
    figures, ranks = {}, {}
    for name, runs, split in groups:
        runs = [r for r in runs if r["nav"] == "strapdown"]
        for s, seeds in split.items():
            ranks[(name, s)] = mean_run_rank(runs, label, seeds)
            for lab, a in representative.items():
                figures[(name, s, lab)] = Figures(select(runs, "strapdown", a, seeds))
    order = {}
    for key, r in ranks.items():
        for i, lab in enumerate(sorted(r, key=lambda l: (r[l], l)), 1):
            order[key + (lab,)] = i
    labels = sorted(representative, key=lambda l: (ranks[("our simulator", "validation")][l], l))
    head = ["algorithm", "thesis (real runs): displacement / turn",
            "our sim **T** (1-2)", "our sim **V** (3-8)", "indsim **T** (1-2)", "indsim **V** (3-4)",
            "place: our sim T / V", "place: indsim T / V"]
    out = ["| " + " | ".join(head) + " |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for lab in labels:
        cells = [lab, " / ".join(thesis_cells(lab))]
        for name, _, split in groups:
            for s in split:
                f = figures[(name, s, lab)]
                cells.append(f"{pct(f.displacement)} / {pct(f.turn)} / {pct(f.final)} / {leg_cell(f)}")
        for name in ("our simulator", "indsim"):
            cells.append(f"{order[(name, 'tuning', lab)]} / {order[(name, 'validation', lab)]}")
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def seed_table(data):
    """The default estimator per seed, both simulators, magnetometer only and + dance."""
    head = ["simulator", "seed", "split", "magnetometer: displacement", "turn", "final", "leg", "worst leg",
            "+ dance: displacement", "turn", "final", "leg", "worst leg"]
    out = ["| " + " | ".join(head) + " |", "|---|---:|---|" + "---:|" * (len(head) - 3)]
    for simulator, label in (("oursim", "ours"), ("indsim", "indsim")):
        split = split_seeds(simulator)
        for s, seeds in split.items():
            for seed in seeds:
                cells = [label, str(seed), "**T**" if s == "tuning" else "**V**"]
                for condition in ("mag", "dance"):
                    f = Figures(select(data[(simulator, condition)], "strapdown", DEFAULT, [seed]))
                    cells += [pct(f.displacement), pct(f.turn), pct(f.final), leg_cell(f), worst_leg_cell(f)]
                out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def thesislike_table(runs):
    rows = ranked_rows(runs, "thesis", OURSIM)
    head = ["algorithm", "thesis: displacement (table 20)", "thesis: turn (table 21)",
            "**T** seeds 1-2: displacement", "turn", "final", "**V** seeds 3-8: displacement", "turn", "final"]
    out = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for lab, f, _ in rows:
        missed = f["tuning"].corner_misses or f["validation"].corner_misses
        cells = [lab + (" †" if missed else ""), *thesis_cells(lab)]
        for s in ("tuning", "validation"):
            cells += [pct(f[s].displacement), pct(f[s].turn), pct(f[s].final)]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + corner_note([(lab, f) for lab, f, _ in rows])


def default_per_experiment(data):
    head = ["experiment", "length [m]", "thesis: best (algorithm)", "thesis: Mahony", "thesis: Madgwick",
            "our sim **T** (1-2)", "our sim **V** (3-8)", "indsim **T** (1-2)", "indsim **V** (3-4)"]
    out = ["| " + " | ".join(head) + " |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    ours, ind = data[("oursim", "mag")], data[("indsim", "mag")]
    for e in EXPERIMENTS:
        length = select(ours, "strapdown", DEFAULT, None, e)[0]["length_m"]
        cells = [e, length, *THESIS_PER_EXPERIMENT[e]]
        for runs, split in ((ours, OURSIM), (ind, INDSIM)):
            for s, seeds in split.items():
                f = Figures(select(runs, "strapdown", DEFAULT, seeds, e))
                cells.append(f"{pct(f.displacement)} / {pct(f.turn)} / {pct(f.final)} / {leg_cell(f)} ({worst_leg_cell(f)})")
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def every_estimator_per_experiment(runs, simulator, s):
    split = split_seeds(simulator)
    seeds = split[s]
    order = ranked_rows(runs, "strapdown", {"tuning": seeds, "validation": seeds})
    head = ["algorithm"] + EXPERIMENTS + ["mean"]
    out = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    _, representative = groups_of([r for r in runs if r["nav"] == "strapdown"])
    for lab, overall, _ in order:
        a = representative[lab]
        cells = [lab]
        for e in EXPERIMENTS:
            f = Figures(select(runs, "strapdown", a, seeds, e))
            cells.append(f"{pct(f.displacement)} / {pct(f.turn)} / {pct(f.final)} / {leg_cell(f)}")
        f = overall["validation"]
        cells.append(f"{pct(f.displacement)} / {pct(f.turn)} / {pct(f.final)} / {leg_cell(f)}")
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def blocks(data, commit):
    b = {"commit": f"`{commit}` on {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d}", "summary": summary_table(data), "seeds": seed_table(data),
         "default-per-experiment": default_per_experiment(data)}
    for simulator, condition, nav, thesis in (
            ("oursim", "mag", "strapdown", True), ("oursim", "mag", "thesis", True),
            ("oursim", "dance", "strapdown", False), ("oursim", "all", "strapdown", False),
            ("oursim", "all", "thesis", False), ("indsim", "mag", "strapdown", True),
            ("indsim", "mag", "thesis", True), ("indsim", "dance", "strapdown", False)):
        b[f"{simulator}-{condition}-{nav}"] = overall_table(data[(simulator, condition)], simulator, nav, thesis)
    b["oursim-thesislike"] = thesislike_table(data[("oursim", "thesislike")])
    for simulator in ("oursim", "indsim"):
        for s, seeds in split_seeds(simulator).items():
            b[f"{simulator}-mag-per-experiment-{s}"] = every_estimator_per_experiment(data[(simulator, "mag")], simulator, s)
    return b


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: tables.py CSV_DIR RESULTS_MD COMMIT")
    csv_dir, doc_path, commit = sys.argv[1:]
    data = load(csv_dir)
    generated = blocks(data, commit)
    with open(doc_path) as f:
        doc = f.read()
    used = set()

    def replace(m):
        name = m.group(1)
        if name not in generated:
            sys.exit(f"tables.py: {doc_path} has a block '{name}' this script does not make")
        used.add(name)
        inline = "\n" not in m.group(0)
        body = generated[name]
        return (f"<!-- generated:{name} -->{body}<!-- /generated:{name} -->" if inline
                else f"<!-- generated:{name} -->\n{body}\n<!-- /generated:{name} -->")

    doc = re.sub(r"<!-- generated:([a-z0-9-]+) -->.*?<!-- /generated:\1 -->", replace, doc, flags=re.S)
    missing = sorted(set(generated) - used)
    if missing:
        sys.exit(f"tables.py: {doc_path} lacks the blocks {', '.join(missing)}")
    with open(doc_path, "w") as f:
        f.write(doc)


if __name__ == "__main__":
    main()
