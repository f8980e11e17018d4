"""momenta.dbc read by a third-party DBC parser (Debian's python3-canmatrix) and by
momenta-dbc-decode must give the same frames and values: random payloads for every message
are decoded by both and compared signal by signal. The C++ codec agrees with
momenta-dbc-decode's reader (momenta_can_catalogue_tests), so this also ties the codec to a
reader Momenta did not write, and shows the DBC is standard enough for common tools.

usage: check_dbc_with_canmatrix.py DBC DECODER   (exit 0 pass, 1 mismatch, 77 canmatrix missing)
"""
import json
import random
import subprocess
import sys
import tempfile

SKIP = 77


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    dbc_path, decoder = sys.argv[1], sys.argv[2]
    try:
        import canmatrix.formats
    except ImportError:
        print("skipped: python3-canmatrix is not installed (apt-get install python3-canmatrix)")
        return SKIP
    db = canmatrix.formats.loadp_flat(dbc_path)
    rng = random.Random(20261213)
    lines, expected = [], []
    for frame in db.frames:
        if not frame.signals:
            print(f"FAIL {frame.name}: canmatrix sees no signals")
            return 1
        for _ in range(50):
            payload = bytes(rng.randrange(256) for _ in range(frame.size))
            ident = frame.arbitration_id.id
            fmt = "%08X" if frame.arbitration_id.extended else "%03X"
            sep = "##1" if frame.is_fd else "#"
            lines.append(f"(1.000000) vcan0 {fmt % ident}{sep}{payload.hex().upper()}")
            decoded = frame.decode(payload)
            expected.append((frame, {k: float(v.phys_value) for k, v in decoded.items()}))
    with tempfile.NamedTemporaryFile("w", suffix=".log", delete=False) as log:
        log.write("\n".join(lines) + "\n")
    run = subprocess.run([decoder, "--dbc", dbc_path, log.name], capture_output=True, text=True)
    if run.returncode != 0:
        print(f"FAIL momenta-dbc-decode exit {run.returncode}: {run.stderr.strip()}")
        return 1
    ours = [json.loads(l) for l in run.stdout.splitlines()]
    if len(ours) != len(expected):
        print(f"FAIL {len(ours)} JSON lines for {len(expected)} frames")
        return 1
    failures, compared = 0, 0
    for (frame, theirs), mine in zip(expected, ours):
        if mine["name"] != frame.name or mine["fd"] != bool(frame.is_fd):
            print(f"FAIL id {mine['id']}: ours {mine['name']} fd={mine['fd']}, canmatrix {frame.name} fd={frame.is_fd}")
            failures += 1
            continue
        if set(mine["signals"]) != set(theirs):
            print(f"FAIL {frame.name}: signal sets differ: {sorted(set(mine['signals']) ^ set(theirs))}")
            failures += 1
            continue
        for name, value in theirs.items():
            got = float(mine["signals"][name])
            if abs(got - value) > 1e-9 * max(1.0, abs(value)):
                print(f"FAIL {frame.name}.{name}: momenta-dbc-decode {got}, canmatrix {value}")
                failures += 1
            compared += 1
    print(f"{len(db.frames)} messages, {len(expected)} frames, {compared} signal values compared, {failures} mismatches")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
