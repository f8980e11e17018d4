#!/usr/bin/python3
"""Checks a decoded candump log of the lock-step controller/drives run (tests/can/README.md).

usage: check_can_log.py --contact "MOMENTA-CONTACT body=.. t_contact_us=.. bound_us=.. first_order_us=.." BUS.jsonl

BUS.jsonl: momenta-dbc-decode output (one JSON object per frame, in bus order). Checks:
  1. every frame has a catalogue name, no signal out of its DBC range;
  2. no sequence gap in any stream (per message name; ResidualLo/Hi separately);
  3. heartbeat: Status frames present, every interval (in controller cycles) equals the
     heartbeat period in effect (10 samples, 20 after the ack of the 20 ms write);
  4. the collision event: the first CollisionEvent with detected = 1 comes within
     [first_order - T, bound] after the contact (its timestamp, and its place on the bus:
     the number of command sets before it agree), the last detected event of the
     contact isolates the pushed body, no event names a body beyond it;
  5. the configuration write (transaction 7, heartbeat 20 ms) is acknowledged as applied
     with value 20 and takes effect (3.);
  6. no fault bit in any Status frame.
Exit 0 when all pass, 1 otherwise (each failure on stderr), 2 on usage errors."""
import json
import sys

PERIOD_US = 1000
FAIL = []


def fail(msg):
    FAIL.append(msg)
    print("check_can_log: FAIL: " + msg, file=sys.stderr)


def main(argv):
    if len(argv) != 4 or argv[1] != "--contact":
        print(__doc__, file=sys.stderr)
        return 2
    contact = dict(kv.split("=", 1) for kv in argv[2].split()[1:] if "=" in kv)
    try:
        body = int(contact["body"])
        t_contact = int(contact["t_contact_us"])
        bound = int(contact["bound_us"])
        first_order = int(contact["first_order_us"])
    except (KeyError, ValueError) as e:
        print("check_can_log: bad --contact line (%s): %s" % (e, argv[2]), file=sys.stderr)
        return 2
    frames = []
    with open(argv[3]) as f:
        for n, line in enumerate(f, 1):
            try:
                frames.append(json.loads(line))
            except ValueError as e:
                print("check_can_log: %s:%d: not JSON (%s)" % (argv[3], n, e), file=sys.stderr)
                return 2

    # 1. names and ranges
    for i, fr in enumerate(frames):
        if fr.get("error") or not fr.get("name"):
            fail("frame %d (id %s) is not a catalogue message" % (i, fr.get("id")))
        if fr.get("out_of_range"):
            fail("frame %d %s: signals out of range %s" % (i, fr.get("name"), fr["out_of_range"]))

    # 2. sequence gaps, per stream
    last = {}
    gaps = 0
    for i, fr in enumerate(frames):
        name, sig = fr.get("name"), fr.get("signals", {})
        if name in ("ConfigWrite", "ConfigAck") or "sequence" not in sig:
            continue
        s = int(sig["sequence"])
        if name in last and (last[name] + 1) % 256 != s:
            gaps += 1
            if gaps <= 5:
                fail("sequence gap in %s at frame %d: %d -> %d" % (name, i, last[name], s))
        last[name] = s
    if gaps > 5:
        fail("%d sequence gaps in all" % gaps)

    # Walk the bus in order. Positions are counted in the controller's own command sets
    # (JointCommand6 or JointCommandsFd): its reports of cycle k follow its commands of cycle
    # k from the same socket, so their order is fixed, while the drives' next sample may
    # overtake the reports (it answers the commands at once).
    cmd_name = None
    for fr in frames:
        if fr.get("name") in ("JointCommandsFd", "JointCommand6"):
            cmd_name = fr["name"]
            break
    if cmd_name is None:
        fail("no command frames on the bus")
        return 1
    samples = 0
    cycles = 0
    status_at, events, ack = [], [], None
    for fr in frames:
        name, sig = fr.get("name"), fr.get("signals", {})
        if name in ("JointStatesFd", "JointState6"):
            samples += 1
        elif name == cmd_name:
            cycles += 1
        elif name == "Status":
            status_at.append(cycles)
            if int(sig["fault_word"]) != 0:
                fail("Status of cycle %d carries fault word 0x%08x" % (cycles - 1, int(sig["fault_word"])))
        elif name == "CollisionEvent":
            events.append((cycles, sig))
        elif name == "ConfigAck" and int(sig["transaction"]) == 7:
            ack = (cycles, sig)
    print("check_can_log: %d frames, %d joint-state samples, %d command sets, %d Status, %d CollisionEvent" %
          (len(frames), samples, cycles, len(status_at), len(events)))

    # 5. config ack
    if ack is None:
        fail("no ConfigAck for transaction 7")
    else:
        a_samples, a = ack
        if int(a["result"]) != 0 or abs(float(a["value"]) - 20.0) > 1e-3 or int(a["parameter"]) != 13:
            fail("ConfigAck transaction 7: result %s value %s parameter %s (want applied, 20, 13)" %
                 (a["result"], a["value"], a["parameter"]))
        print("check_can_log: config write acknowledged in cycle %d" % (a_samples - 1))

    # 3. heartbeat intervals (the ack is sent in cycle k, the new period counts from there)
    if len(status_at) < 5:
        fail("heartbeat: only %d Status frames" % len(status_at))
    ack_sample = ack[0] if ack else None
    before, after = set(), set()
    for p, q in zip(status_at, status_at[1:]):
        if ack_sample is not None and p >= ack_sample:
            after.add(q - p)
        elif ack_sample is None or q < ack_sample:
            before.add(q - p)
    if before and before != {10}:
        fail("heartbeat before the write: intervals %s cycles, want 10" % sorted(before))
    if ack_sample is not None and after != {20}:
        fail("heartbeat after the write: intervals %s cycles, want 20 (the write did not take effect)" % sorted(after))
    print("check_can_log: heartbeat intervals before %s, after %s cycles" % (sorted(before), sorted(after)))

    # 4. the event
    detected = [(n, e) for n, e in events if int(e["detected"]) == 1]
    if not detected:
        fail("no CollisionEvent with detected = 1")
    else:
        n, e = detected[0]
        delay_ts = int(e["timestamp_us"]) - t_contact
        delay_bus = (n - 1) * PERIOD_US - t_contact
        print("check_can_log: event level %s body %s: delay %d us (bus position %d us), bound %d us, first-order %d us" %
              (e["level"], e["isolated_body"], delay_ts, delay_bus, bound, first_order))
        if delay_ts != delay_bus:
            fail("event timestamp delay %d us disagrees with its bus position %d us" % (delay_ts, delay_bus))
        if not (first_order - PERIOD_US <= delay_ts <= bound):
            fail("detection delay %d us outside [%d, %d] us" % (delay_ts, first_order - PERIOD_US, bound))
        # the last detected event before the contact episode ends names the body
        last_body = int(detected[-1][1]["isolated_body"])
        if last_body != body:
            fail("isolated body %d, want %d" % (last_body, body))
        beyond = [int(e["isolated_body"]) for _, e in events if int(e["isolated_body"]) > body]
        if beyond:
            fail("events name bodies beyond the contact: %s" % beyond)
    print("check_can_log: %s" % ("PASSED" if not FAIL else "FAILED (%d)" % len(FAIL)))
    return 0 if not FAIL else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
