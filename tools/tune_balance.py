#!/usr/bin/env python3
"""Tune the firmware's gyro balance gains in the firmware-in-the-loop twin (`gaitc check --firmware`).

The gains (hip roll, knee, ankle pitch, ankle roll; firmware/core/balance.h) are chosen by the share of
perturbed worlds (`--sweep`: masses, centres of mass, friction, compliance slopes, backlash, start tilt,
a sideways push) in which the robot walks, over several gaits at once, so that no gain is fitted to one
gait. A world counts only if the robot stays up and also gets where the gait goes: at least half the
forward travel of the same gait played open loop in the unperturbed world, and a heading drift at most
10 degrees beyond that run's (a balance that keeps the robot up by stepping in place, or by walking in a
circle, is no use to anyone). The search is coordinate-wise on a grid of non-negative multiples of the
DARwIn-OP-derived magnitudes, starting from balance off (0,0,0,0), one pass by default (--passes); a
candidate replaces the current gains only when it makes more worlds walk (worst gait first, then all
gaits together), so a gain that does not help stays at zero.

Twenty worlds are a noisy judge (one world is 5 %), so the search only proposes: each set of gains it kept
on its way is then measured on 50 worlds it never saw (validation seeds) and the best of them there is
the result, which is finally measured on 50 more fresh worlds (test seeds), next to balance off and to the
DARwIn-OP-derived gains, so the report says whether it generalises. Sweeps are deterministic, so their
results are cached (--cache) and a rerun only simulates what it has not seen.

Run from the repository root after a host build (`tools/run demo` builds it):

    .venv/bin/python tools/tune_balance.py --out build/tune_balance.json

It takes about 40 minutes on two cores (10 strides a world). The gaits are the built-in walk compiled
with gaitc's defaults (the robust recipe, README "gaitc compile") and the stock RoboPlus forward walk,
made in --tables if missing.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from gaittools.files import write_atomic  # tools/ is the script's own folder, first on sys.path

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_GAITC = REPO_ROOT / "build" / "host" / "host" / "gaitc" / "gaitc"
STOCK_MTN = REPO_ROOT.parent / "shared" / "data" / "roboplus" / "bio_prm_soccertypea_en.mtn"

GROUPS = ("hip roll", "knee", "ankle pitch", "ankle roll")
# The DARwIn-OP's gains scaled to the AX-12A and the CM-530's ADC (firmware/core/balance.h), the unit of
# the search grid: 1/256 servo unit per 12-bit count.
DARWIN_GAINS = (32, 19, 58, 64)
# Non-negative: the signs are the robot's (firmware/robot/bioloid.c), and in the twin each group alone with
# its sign keeps the robust walk up while the opposite sign makes it fall (firmware/README.md).
GRID_MULTIPLES = (0.0, 0.5, 1.0, 1.5, 2.0)
# The search visits the pitch groups first: in the twin they are the ones that stabilise every gait tried.
SEARCH_ORDER = (2, 1, 3, 0)
SWEEP_EXIT_SOME_FELL = 5  # gaitc check --sweep: not every world walked (not an error)
# A world walks for the tuning when it travels at least this share of the open-loop run's distance.
TRAVEL_SHARE_MIN = 0.5
# ... and turns at most this much more than it (degrees).
HEADING_EXCESS_MAX_DEG = 10.0

# The stock walk runs its ankles at compliance level 6 (slope 64) and its arms at 7 (README, import-mtn).
STOCK_SLOPES = ["--slope", "1:128,2:128,15:64,16:64,17:64,18:64"]


@dataclass(frozen=True)
class Gait:
    name: str
    table: Path
    check_arguments: tuple[str, ...]


def run(command: list[str], accept: tuple[int, ...] = (0,)) -> str:
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode not in accept:
        tail = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise SystemExit(f"tune_balance.py: {' '.join(command[:3])} ... exited {done.returncode}: {tail}")
    return done.stdout


def ensure_tables(gaitc: Path, folder: Path) -> list[Gait]:
    folder.mkdir(parents=True, exist_ok=True)
    robust, stock = folder / "robust_builtin.gtbl", folder / "stock_walk.gtbl"
    if not robust.exists():
        print(f"compiling the robust built-in walk into {robust} (about a minute)", file=sys.stderr)
        # gaitc's defaults, without the gate: its check uses the very gains being tuned.
        run([str(gaitc), "compile", "--motion", "builtin", "--no-report", "--no-check", "-o", str(robust)])
    if not stock.exists():
        run([str(gaitc), "import-mtn", str(STOCK_MTN), "--pages", "5,6", "-o", str(stock)])
    return [Gait("robust built-in walk", robust, ()), Gait("stock RoboPlus walk", stock, tuple(STOCK_SLOPES))]


class Twin:
    """Runs sweeps in the twin and remembers them: the search asks for the same gains more than once."""

    def __init__(self, gaitc: Path, gaits: list[Gait], worlds: int, strides: int, push_n_s: float, jobs: int,
                 cache: Path | None):
        self.gaitc, self.gaits, self.worlds, self.strides, self.push_n_s = gaitc, gaits, worlds, strides, push_n_s
        self.pool = ThreadPoolExecutor(max_workers=jobs)
        self.cache = cache
        # The sweeps' per-world results by command line (their inputs: table, options, seeds).
        self.memo: dict[str, list[dict]] = json.loads(cache.read_text()) if cache and cache.exists() else {}
        # Each gait played open loop in the unperturbed world: the travel to match, the drift not to exceed.
        self.reference = [
            json.loads(run([str(gaitc), "check", str(gait.table), *gait.check_arguments, "--strides", str(strides),
                            "--json"])) for gait in gaits]
        print("open loop: " + ", ".join(f"{g.name} {1e3 * r['forward_m']:.0f} mm, {r['heading_drift_deg']:.1f} deg"
                                        for g, r in zip(gaits, self.reference)), file=sys.stderr)

    @staticmethod
    def goes(world: dict, reference: dict) -> bool:
        return (world["walked"] and world["forward_m"] >= TRAVEL_SHARE_MIN * reference["forward_m"] and
                abs(world["heading_drift_deg"]) <= abs(reference["heading_drift_deg"]) + HEADING_EXCESS_MAX_DEG)

    def sweep(self, command: list[str]) -> list[dict]:
        key = " ".join(command[1:])  # not the gaitc path: the same build in another folder gives the same
        if key not in self.memo:
            self.memo[key] = json.loads(run(command, accept=(0, SWEEP_EXIT_SOME_FELL)))["results"]
        return self.memo[key]

    def shares(self, gains: tuple[int, ...], seed: int, worlds: int | None = None) -> tuple[float, ...]:
        """Per gait, the share of `worlds` worlds from `seed` on in which the robot walks and gets there."""
        commands = [[str(self.gaitc), "check", str(gait.table), *gait.check_arguments, "--firmware",
                     "--strides", str(self.strides), "--sweep", str(worlds or self.worlds), "--seed", str(seed),
                     "--sweep-push-n-s", str(self.push_n_s), "--json",
                     "--balance-gains", ",".join(str(g) for g in gains)] for gait in self.gaits]
        results = list(self.pool.map(self.sweep, commands))
        if self.cache:
            write_atomic(self.cache, json.dumps(self.memo).encode())
        return tuple(sum(self.goes(world, reference) for world in worlds_run) / len(worlds_run)
                     for worlds_run, reference in zip(results, self.reference))


def score(shares: tuple[float, ...]) -> tuple[float, float]:
    """Worst gait first, then all gaits together."""
    return (min(shares), sum(shares))


def search(twin: Twin, seed: int, passes: int) -> tuple[list[tuple[int, ...]], list[dict]]:
    """The coordinate search; returns the gains it kept, in order, and every candidate it tried."""
    gains = (0, 0, 0, 0)
    best = twin.shares(gains, seed)
    kept_path = [gains]
    log = [{"gains": list(gains), "shares": list(best), "kept": True}]
    print(f"start {gains}: {best}", file=sys.stderr)
    for pass_index in range(passes):
        changed = False
        for group in SEARCH_ORDER:
            for multiple in GRID_MULTIPLES:
                candidate = list(gains)
                candidate[group] = round(multiple * DARWIN_GAINS[group])
                candidate = tuple(candidate)
                if candidate == gains:
                    continue
                shares = twin.shares(candidate, seed)
                kept = score(shares) > score(best)
                log.append({"gains": list(candidate), "shares": list(shares), "kept": kept})
                print(f"pass {pass_index + 1} {GROUPS[group]:<11} {candidate}: "
                      f"{', '.join(f'{s:.0%}' for s in shares)}{'  <- kept' if kept else ''}", file=sys.stderr)
                if kept:
                    gains, best, changed = candidate, shares, True
                    kept_path.append(gains)
        if not changed:
            break
    return kept_path, log


def describe(shares: tuple[float, ...], gaits: list[Gait]) -> str:
    return ", ".join(f"{gait.name} {share:.0%}" for gait, share in zip(gaits, shares))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--gaitc", type=Path, default=DEFAULT_GAITC)
    parser.add_argument("--tables", type=Path, default=REPO_ROOT / "build" / "tune_balance",
                        help="folder of the gaits tuned on (made if missing)")
    parser.add_argument("--worlds", type=int, default=20, help="perturbed worlds per gait and candidate")
    parser.add_argument("--validation-worlds", type=int, default=50)
    parser.add_argument("--strides", type=int, default=10)
    parser.add_argument("--push-n-s", type=float, default=0.2, help="the sweep's sideways push, N*s")
    parser.add_argument("--seed", type=int, default=1, help="first seed of the tuning worlds")
    parser.add_argument("--validation-seed", type=int, default=1001)
    parser.add_argument("--test-seed", type=int, default=2001)
    parser.add_argument("--cache", type=Path, default=REPO_ROOT / "build" / "tune_balance" / "sweeps.json",
                        help="the sweeps' results, kept between runs")
    parser.add_argument("--passes", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, help="write the search and the validation as JSON")
    options = parser.parse_args()
    if not options.gaitc.exists():
        print(f"tune_balance.py: {options.gaitc}: no gaitc (build the host tools: tools/run demo)", file=sys.stderr)
        return 1

    gaits = ensure_tables(options.gaitc, options.tables)
    if options.cache:
        options.cache.parent.mkdir(parents=True, exist_ok=True)
    twin = Twin(options.gaitc, gaits, options.worlds, options.strides, options.push_n_s, options.jobs, options.cache)
    kept_path, log = search(twin, options.seed, options.passes)

    # The search's proposals on fresh worlds: the best there is the result (worst gait first).
    validation = []
    for gains in kept_path:
        shares = twin.shares(gains, options.validation_seed, options.validation_worlds)
        validation.append({"gains": list(gains), "shares": list(shares)})
        print(f"validation {gains}: {describe(shares, gaits)}", file=sys.stderr)
    tuned = tuple(max(validation, key=lambda entry: score(tuple(entry["shares"])))["gains"])

    test = {}
    for label, gains in (("balance off", (0, 0, 0, 0)), ("DARwIn-OP-derived", DARWIN_GAINS), ("tuned", tuned)):
        shares = twin.shares(gains, options.test_seed, options.validation_worlds)
        test[label] = {"gains": list(gains), "shares": dict(zip((g.name for g in gaits), shares))}
    print(f"\ntuned gains (hip roll, knee, ankle pitch, ankle roll): {','.join(map(str, tuned))}")
    print(f"search: {options.worlds} worlds per gait from seed {options.seed}; the kept gains on "
          f"{options.validation_worlds} worlds from seed {options.validation_seed}:")
    for entry in validation:
        print(f"  {','.join(map(str, entry['gains'])):<14} {describe(tuple(entry['shares']), gaits)}")
    print(f"test: {options.validation_worlds} worlds per gait from seed {options.test_seed}, "
          f"{options.strides} strides, push {options.push_n_s} N*s")
    for label, entry in test.items():
        shares = ", ".join(f"{name} {share:.0%}" for name, share in entry["shares"].items())
        print(f"  {label:<18} {','.join(map(str, entry['gains'])):<14} {shares}")
    if options.out:
        report = {"worlds": options.worlds, "strides": options.strides, "push_n_s": options.push_n_s,
                  "seed": options.seed, "validation_seed": options.validation_seed, "test_seed": options.test_seed,
                  "tables": [str(g.table) for g in gaits], "tuned": list(tuned), "search": log,
                  "validation": validation, "test": test}
        write_atomic(options.out, (json.dumps(report, indent=2) + "\n").encode())
    return 0


if __name__ == "__main__":
    sys.exit(main())
