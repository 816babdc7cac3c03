#!/usr/bin/env python3
"""The bench plan as a Snakemake workflow (workflow/Snakefile), against the built-in runner.

  test_snakemake.py HYLIVO SOURCE_DIR WORK_DIR          checks 1-4
  test_snakemake.py HYLIVO SOURCE_DIR WORK_DIR slurm    check 5

1. A tiny plan (2 short simulated sequences x lio, sd) run by `snakemake --cores 2` and by `hylivo bench` (the
   built-in runner, on a copy of the sequences Snakemake simulated: the simulation is most of the time here):
   the reports' tables are equal (same rows, order aside) but for what is timed (real-time factor, stage
   times, CPU and memory), whose tables must have the same rows.
2. A second invocation (through `hylivo bench --engine snakemake`) runs nothing.
3. Deleting one run folder reruns exactly that run (and the report), nothing else; a changed sequence in the
   plan reruns that sequence and its runs (a dry-run says so), nothing else.
4. `snakemake --profile workflow/profiles/slurm --dry-run` on the default plan lists every job with its
   Slurm resources (no cluster needed).
5. The Slurm profile for real through Snakemake's own Slurm executor, with stand-ins for sbatch, sacct and
   srun (tests/fake_slurm: each job runs here): a plan of one sequence x lio, xfeat_mnn is submitted as
   four sbatch jobs with the profile's partition, time and memory and the declared cores, and reported.
"""
import csv
import os
import re
import shutil
import subprocess
import sys

TINY_PLAN = """name: tiny
configurations: [lio, sd]
sequences:
  - {name: steady, scenario: steady, seed: 1, duration_s: 3}
  - {name: cave, scenario: cave, seed: 2, duration_s: 3}
"""
# Tables made from trajectories and per-frame values (equal between two runs of the same binary), less
# their timed columns.
DETERMINISTIC = ["accuracy.csv", "drift.csv", "exposure.csv"]
TIMED_COLUMNS = {"realtime_factor"}
# Tables of times and resources: the same rows (first column), other numbers.
TIMED = ["stages.csv", "resources.csv"]

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)
    return condition


def run(argv, log):
    with open(log, "w") as out:
        r = subprocess.run(argv, stdout=out, stderr=subprocess.STDOUT, text=True)
    text = open(log).read()
    if r.returncode != 0:
        print(text[-4000:])
        sys.exit(f"FAIL: {' '.join(argv)} exited with {r.returncode} (log: {log})")
    return text


def rows(path):
    with open(path) as f:
        table = list(csv.reader(f))
    keep = [i for i, name in enumerate(table[0]) if name not in TIMED_COLUMNS]
    return [[row[i] for i in keep] for row in table]


def executed(log, rule):
    """The wildcards of each job of `rule` that Snakemake started, from its log."""
    jobs = re.findall(rf"^rule {rule}:\n(.*?)\n\n", log, re.S | re.M)
    return [re.search(r"wildcards: (.*)", j).group(1) if "wildcards:" in j else "" for j in jobs]


def dry_run_jobs(text):
    """rule name -> list of (wildcards, resources) of a dry-run's job list."""
    jobs = {}
    for block in re.findall(r"^(?:local)?rule (\w+):\n(.*?)(?:\n\n|\Z)", text, re.S | re.M):
        rule, body = block
        wildcards = re.search(r"wildcards: (.*)", body)
        resources = re.search(r"resources: (.*)", body)
        jobs.setdefault(rule, []).append((wildcards.group(1) if wildcards else "",
                                          resources.group(1) if resources else ""))
    return jobs


def slurm_profile(hylivo, source):
    with open("one.yaml", "w") as f:
        f.write("name: one\nconfigurations: [lio, xfeat_mnn]\n"
                "sequences:\n  - {name: steady, scenario: steady, seed: 1, duration_s: 2}\n")
    env = dict(os.environ, FAKE_SLURM_DIR=os.path.abspath("fake_slurm"), USER=os.environ.get("USER", "tester"),
               PATH=os.path.join(source, "workflow/tests/fake_slurm") + os.pathsep + os.environ["PATH"])
    argv = ["snakemake", "--snakefile", os.path.join(source, "workflow", "Snakefile"),
            "--profile", os.path.join(source, "workflow/profiles/slurm"),
            "--max-status-checks-per-second", "1",  # the profile's 1 in 30 s suits a cluster, not a test
            "--config", "plan=one.yaml", "out=slurm", f"hylivo={hylivo}"]
    with open("slurm.log", "w") as out:
        r = subprocess.run(argv, stdout=out, stderr=subprocess.STDOUT, env=env)
    if not check(r.returncode == 0, f"snakemake with the Slurm profile exited with {r.returncode} (slurm.log)"):
        print(open("slurm.log").read()[-4000:])
        return
    submissions = open("fake_slurm/submissions.txt").read().splitlines()
    check(len(submissions) == 4, f"4 sbatch jobs (got {len(submissions)})")
    by_job = {re.search(r"-J (\S+)", s).group(1): s for s in submissions}
    for name, options in by_job.items():
        check(" -p main" in options and " -t 60" in options, f"{name}: the profile's partition and time ({options})")
    expected = {"sequence": ("--mem 2000", "--cpus-per-task=2"), "report": ("--mem 2000", "--cpus-per-task=1")}
    for name, options in by_job.items():
        rule = name.split("_")[1]
        if rule in expected:
            check(all(o in options for o in expected[rule]), f"{name}: {expected[rule]} ({options})")
    runs = [s for s in submissions if "--target-jobs 'run:" in s]
    cores = sorted(re.search(r"--cpus-per-task=(\d+)", s).group(1) + ("x" if "xfeat_mnn" in s else "l")
                   for s in runs)
    check(cores == ["1l", "2x"] and all("--mem 4000" in s for s in runs),
          f"runs: lio on 1 core, xfeat_mnn on 2, the profile's memory ({runs})")
    table = rows("slurm/report/accuracy.csv")
    check(["steady", "lio", "ok"] == table[1][:3] and table[2][:2] == ["steady", "xfeat_mnn"],
          f"the report of the cluster's runs ({table})")


def main():
    hylivo, source, work = os.path.realpath(sys.argv[1]), sys.argv[2], sys.argv[3]
    if shutil.which("snakemake") is None:
        sys.exit("FAIL: snakemake is not installed; ./hylivo test installs it (deps/optional/snakemake.txt), "
                 "or: apt-get install snakemake")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    os.chdir(work)
    if sys.argv[4:] == ["slurm"]:
        slurm_profile(hylivo, source)
        if failures:
            sys.exit(f"{len(failures)} check(s) failed")
        print("ok: the Slurm profile submits every job with its resources (stand-in sbatch)")
        return
    with open("tiny.yaml", "w") as f:
        f.write(TINY_PLAN)
    snakefile = os.path.join(source, "workflow", "Snakefile")
    snakemake = ["snakemake", "--snakefile", snakefile, "--config", "plan=tiny.yaml", "out=smk",
                 f"hylivo={hylivo}", "--cores", "2"]

    # 1. the same report from both engines
    first = run(snakemake, "smk1.log")
    shutil.copytree("smk/sequences", "builtin/sequences")
    run([hylivo, "bench", "--plan", "tiny.yaml", "--out", "builtin"], "builtin.log")
    check(sorted(executed(first, "run")) == sorted(f"seq={s}, conf={c}" for s in ["steady", "cave"]
                                                   for c in ["lio", "sd"]), "snakemake ran every run once")
    check(len(executed(first, "sequence")) == 2 and len(executed(first, "report")) == 1,
          "snakemake ran each sequence and the report once")
    for table in DETERMINISTIC + TIMED:
        a, b = f"builtin/report/{table}", f"smk/report/{table}"
        if not check(os.path.exists(a) == os.path.exists(b), f"{table} written by both engines or neither"):
            continue
        if not os.path.exists(a):
            continue
        ra, rb = rows(a), rows(b)
        if table in TIMED:
            ra, rb = [r[:1] for r in ra], [r[:1] for r in rb]
        check(ra[0] == rb[0] and sorted(ra[1:]) == sorted(rb[1:]), f"{table}: the same rows from both engines")
    accuracy = rows("smk/report/accuracy.csv")
    check(len(accuracy) == 5 and all(r[2] == "ok" and r[3] != "" for r in accuracy[1:]),
          f"accuracy.csv has an APE per run ({accuracy})")
    check(os.path.exists("smk/report/index.html") and os.path.exists("smk/plan.yaml"), "report and plan.yaml written")

    # 2. nothing to do the second time
    stamps = {p: os.path.getmtime(p) for p in [f"smk/runs/{s}/{c}/bench.json" for s in ["steady", "cave"]
                                                for c in ["lio", "sd"]]}
    second = run([hylivo, "bench", "--plan", "tiny.yaml", "--out", "smk", "--engine", "snakemake", "-j", "2"],
                 "smk2.log")
    check("Nothing to be done" in second and not executed(second, "run"), "a second invocation does nothing")

    # 3. a deleted run folder: that run again, and the report
    shutil.rmtree("smk/runs/cave/sd")
    third = run(snakemake, "smk3.log")
    check(executed(third, "run") == ["seq=cave, conf=sd"], f"only cave x sd rerun (ran: {executed(third, 'run')})")
    check(not executed(third, "sequence") and len(executed(third, "report")) == 1, "no simulation; the report again")
    check(all(os.path.getmtime(p) == t for p, t in stamps.items() if "cave/sd" not in p), "other runs untouched")
    check(sorted(rows("smk/report/accuracy.csv")) == sorted(rows("builtin/report/accuracy.csv")),
          "the rerun gives the same accuracy table")

    with open("tiny2.yaml", "w") as f:
        f.write(TINY_PLAN.replace("seed: 1, duration_s: 3", "seed: 1, duration_s: 3.5"))
    changed = dry_run_jobs(run(snakemake[:4] + ["plan=tiny2.yaml"] + snakemake[5:] + ["--dry-run"], "changed.log"))
    check([w for w, _ in changed.get("sequence", [])] == ["seq=steady"] and
          sorted(w for w, _ in changed.get("run", [])) == ["seq=steady, conf=lio", "seq=steady, conf=sd"],
          f"a changed sequence reruns it and its runs only (dry-run: {changed})")
    check("Params have changed" in open("changed.log").read(), "the reason given is the changed params")

    # 4. the Slurm profile's dry-run on the default plan
    dry = run(["snakemake", "--snakefile", snakefile, "--profile", os.path.join(source, "workflow/profiles/slurm"),
               "--dry-run", "--config", "plan=default", "out=default", f"hylivo={hylivo}"], "dry.log")
    jobs = dry_run_jobs(dry)
    check(len(jobs.get("sequence", [])) == 5 and len(jobs.get("run", [])) == 35 and len(jobs.get("report", [])) == 1,
          f"dry-run lists 5 sequences, 35 runs, 1 report (got { {k: len(v) for k, v in jobs.items()} })")
    for rule in ["sequence", "run", "report"]:
        for wildcards, resources in jobs.get(rule, []):
            for key in ["mem_mb=", "cpus_per_task=", "slurm_partition=", "runtime="]:
                check(key in resources, f"dry-run: {rule} {wildcards} has {key} (resources: {resources})")
    threads = {w: re.search(r"cpus_per_task=(\d+)", r).group(1) for w, r in jobs.get("run", [])
               if "cpus_per_task=" in r}
    check(threads.get("seq=cave, conf=xfeat_mnn") == "2" and threads.get("seq=cave, conf=lio") == "1",
          f"a learned front-end takes 2 cores, lio 1 ({threads.get('seq=cave, conf=xfeat_mnn')}, "
          f"{threads.get('seq=cave, conf=lio')})")
    check(not os.path.exists("default"), "a dry-run writes nothing")

    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print("ok: snakemake workflow matches the built-in runner, resumes, reruns one run, dry-runs on Slurm")


if __name__ == "__main__":
    main()
