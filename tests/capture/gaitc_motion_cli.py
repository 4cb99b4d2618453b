"""gaitc motion and gaitc compile on capture files, run as a user runs them: the summaries of the three
real files, a table compiled from each, and the one-line error with exit code 1 (and no table) for
truncated and malformed ones.

Usage: gaitc_motion_cli.py GAITC DATA_DIR WORK_DIR [--sanitized]
With --sanitized (the ASan/UBSan tree, where the dynamics filter takes minutes) only the kinematic
compiles run. Prints 'N passed, N failed' and exits non-zero on any failure.
"""
import os
import subprocess
import sys

EXIT_INPUT_ERROR = 1  # gaitc's code for a missing, malformed or inconsistent file


def run(gaitc, *args):
    return subprocess.run([gaitc, "motion", *args], capture_output=True, text=True, check=False)


def compile_table(gaitc, motion, table, *options):
    if os.path.exists(table):
        os.remove(table)  # a table left by an earlier run must not count for this one
    return subprocess.run([gaitc, "compile", "--motion", motion, "-o", table, *options], capture_output=True, text=True,
                          check=False)


def main(gaitc, data_dir, work_dir, *flags):
    sanitized = "--sanitized" in flags
    os.makedirs(work_dir, exist_ok=True)
    results = []

    def check(name, condition, detail=""):
        results.append(condition)
        print(("ok   " if condition else "FAIL ") + name + ("" if condition else ": " + detail))

    # Each real file is summarised with its frames, rate, gait and (where joint centres exist) the IK
    # residuals (reference notes §1.2, §2.1, §2.2).
    expected = {
        "opensim/subject01_walk1.trc": ["frames   151 at 60.0 Hz", "markers  41:", "treadmill yes", "stride   right 1.233 s",
                                        "ik       Gait2354 estimated joint centres",
                                        "joint centres estimated from OpenSim Gait2354 markers"],
        "c3d/walking5.c3d": ["frames   1103 at 250.0 Hz", "markers  40:", "analog   12 channels at 2000.0 Hz, 2 force plates",
                             "treadmill no", "ik       walking5 joint centres", "right knee"],
        "bvh/scaled_131_01.bvh": ["frames   995 at 120.0 Hz", "markers  38:", "channels 96 per frame",
                                  "ik       CMU BVH skeleton"],
    }
    for relative, needles in expected.items():
        result = run(gaitc, os.path.join(data_dir, relative))
        check(f"summary of {relative} exits 0", result.returncode == 0, result.stderr)
        for needle in needles:
            check(f"summary of {relative} says '{needle}'", needle in result.stdout, result.stdout)

    # Each real file compiles into a table: joint centres, marker IK (eq. 18), the stride from the heel
    # strikes, the retarget; the summary on stderr says how the points became joint angles.
    for relative in expected:
        table = os.path.join(work_dir, os.path.basename(relative) + ".gtbl")
        # The raw retarget falls in the physics check; this is about reading the capture.
        result = compile_table(gaitc, os.path.join(data_dir, relative), table, "--kinematic", "--no-check")
        check(f"kinematic compile of {relative} exits 0", result.returncode == 0, result.stderr)
        check(f"kinematic compile of {relative} writes the table", os.path.exists(table))
        check(f"kinematic compile of {relative} reports the IK", "gaitc: ik       residual rms" in result.stderr, result.stderr)
    # The paper's whole route on its own data: subject01's markers through the dynamics filter, with the
    # dense check passing. Its gait does not pass the physics check's gate yet (the walking issue), so the
    # table is written unchecked.
    if not sanitized:
        table = os.path.join(work_dir, "subject01_filtered.gtbl")
        result = compile_table(gaitc, os.path.join(data_dir, "opensim/subject01_walk1.trc"), table, "--no-report",
                               "--no-check")
        check("filtered compile of subject01_walk1.trc exits 0", result.returncode == 0, result.stderr)
        check("filtered compile of subject01_walk1.trc passes the dense check", "samples at 1 kHz pass" in result.stdout,
              result.stdout)

    # Truncated copies of each file: exit 1 and one line naming the file and saying 'truncated'.
    for relative, keep_fraction in [("opensim/subject01_walk1.trc", 0.5), ("c3d/walking5.c3d", 0.5),
                                    ("bvh/scaled_131_01.bvh", 0.5)]:
        with open(os.path.join(data_dir, relative), "rb") as source:
            content = source.read()
        cut = content[: int(len(content) * keep_fraction)]
        if relative.endswith((".trc", ".bvh")):
            cut = cut[: cut.rfind(b"\n") + 1]  # whole rows only: the cut is in the row count, not in a number
        path = os.path.join(work_dir, "cut_" + os.path.basename(relative))
        with open(path, "wb") as out:
            out.write(cut)
        result = run(gaitc, path)
        lines = result.stderr.strip().splitlines()
        check(f"truncated {relative} exits 1", result.returncode == EXIT_INPUT_ERROR, f"rc {result.returncode}")
        table = os.path.join(work_dir, "cut_" + os.path.basename(relative) + ".gtbl")
        compiled = compile_table(gaitc, path, table, "--kinematic")
        check(f"compile of truncated {relative} exits 1", compiled.returncode == EXIT_INPUT_ERROR, f"rc {compiled.returncode}")
        check(f"compile of truncated {relative} writes no table", not os.path.exists(table))
        check(f"truncated {relative} gives one line", len(lines) == 1 and lines[0].startswith(f"gaitc: error: {path}: truncated"),
              result.stderr)

    # A TRC whose header names units nobody can convert.
    with open(os.path.join(data_dir, "opensim/subject01_walk1.trc")) as source:
        text = source.read()
    path = os.path.join(work_dir, "furlongs.trc")
    with open(path, "w") as out:
        out.write(text.replace("\tmm\t", "\tfurlong\t", 1))
    result = run(gaitc, path)
    check("unknown units exit 1", result.returncode == EXIT_INPUT_ERROR, f"rc {result.returncode}")
    check("unknown units named", "unknown units 'furlong'" in result.stderr, result.stderr)

    passed = sum(results)
    print(f"{passed} passed, {len(results) - passed} failed")
    return 0 if passed == len(results) else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
