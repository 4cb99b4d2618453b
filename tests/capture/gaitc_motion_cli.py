"""gaitc motion on capture files, run as a user runs it: the summaries of the three real files, and the
one-line error with exit code 1 for truncated and malformed ones.

Usage: gaitc_motion_cli.py GAITC DATA_DIR WORK_DIR
Prints 'N passed, N failed' and exits non-zero on any failure.
"""
import os
import subprocess
import sys

EXIT_INPUT_ERROR = 1  # gaitc's code for a missing, malformed or inconsistent file


def run(gaitc, *args):
    return subprocess.run([gaitc, "motion", *args], capture_output=True, text=True, check=False)


def main(gaitc, data_dir, work_dir):
    os.makedirs(work_dir, exist_ok=True)
    results = []

    def check(name, condition, detail=""):
        results.append(condition)
        print(("ok   " if condition else "FAIL ") + name + ("" if condition else ": " + detail))

    # Each real file is summarised with its frames, rate, gait and (where joint centres exist) the IK
    # residuals (reference notes §1.2, §2.1, §2.2).
    expected = {
        "opensim/subject01_walk1.trc": ["frames   151 at 60.0 Hz", "markers  41:", "treadmill yes", "stride   right 1.233 s",
                                        "ik       none"],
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
    sys.exit(main(*sys.argv[1:4]))
