#!/usr/bin/env python3
"""A third-party Create 2 client against the emulator: pycreate2 (PyPI, the common Python library
for the Create 2) drives `emss-sim stdio --model create2` through a pseudo-terminal, as it would
drive a real Create 2 on /dev/ttyUSB0 at 115200 baud.

    python pycreate2_client.py <path to emss-sim> <map.png> [mm_per_px]

Checks, each against what a real Create 2 answers: start + safe (packet 35 says Safe), a full sensor
read (pycreate2's 142 100, 80 bytes), Drive Direct moving both encoders (43/44) by the counts of the
distance driven, stopping, a stream (148) of the encoders with valid checksummed frames, pause, and
pycreate2's own shutdown (LEDs, digit display, 173 Stop). Prints one JSON line; exit 0 = all passed.
Run by `cargo test -p emss-sim --test create2_clients` when pycreate2 is installed.
"""
import json
import os
import pty
import subprocess
import sys
import time
import tty

MM_PER_COUNT = 3.141592653589793 * 72.0 / 508.8


def fail(msg, log=""):
    print(json.dumps({"ok": False, "error": msg, "emss_sim_log": log[-2000:]}))
    sys.exit(1)


def frames_in(data):
    """Opcode-148 frames (19, n, body, checksum; the sum of all bytes is 0 mod 256)."""
    out, i = [], 0
    while i + 2 < len(data):
        if data[i] != 19:
            i += 1
            continue
        n = data[i + 1]
        end = i + 3 + n
        if end > len(data):
            break
        if sum(data[i:end]) % 256 == 0:
            out.append(bytes(data[i + 2:end - 1]))
            i = end
        else:
            i += 1
    return out


def main():
    sim, png = sys.argv[1], sys.argv[2]
    mm_per_px = sys.argv[3] if len(sys.argv) > 3 else "20"
    from pycreate2 import Create2  # imported here so a missing package is the caller's clear skip

    master, slave = pty.openpty()
    tty.setraw(slave)
    port = os.ttyname(slave)
    child = subprocess.Popen(
        [sim, "stdio", "--map", png, "--mm-per-px", mm_per_px, "--start", "1000,1500,0", "--model", "create2", "--seed", "1"],
        stdin=master, stdout=master, stderr=subprocess.PIPE)
    os.close(master)
    results = {}
    try:
        bot = Create2(port, 115200)
        bot.start()
        bot.safe()
        s = bot.get_sensors()
        if s.open_interface_mode != 2:
            fail(f"after start + safe the OI mode is {s.open_interface_mode}, not 2 (Safe)")
        if s.battery_capacity != 3000:
            fail(f"battery capacity {s.battery_capacity} mAh, expected 3000")
        if any(s.light_bumper):
            fail(f"light bumper {s.light_bumper} in the open room")
        l0, r0 = s.encoder_counts_left, s.encoder_counts_right
        t0 = time.monotonic()
        bot.drive_direct(200, 200)  # pycreate2's order: right, left
        time.sleep(1.0)
        bot.drive_stop()
        t_drive = time.monotonic() - t0
        s = bot.get_sensors()
        dl = (s.encoder_counts_left - l0) % 65536
        dr = (s.encoder_counts_right - r0) % 65536
        # 200 mm/s for about 1 s (pycreate2 sleeps before and after): between 0.8 and the whole
        # wall time of the drive.
        lo, hi = 0.8 * 200 / MM_PER_COUNT, t_drive * 200 / MM_PER_COUNT + 5
        if not (lo <= dl <= hi and lo <= dr <= hi):
            fail(f"encoders moved {dl}, {dr} counts for {t_drive:.2f} s at 200 mm/s (expected {lo:.0}…{hi:.0})")
        if abs(dl - dr) > 2:
            fail(f"straight drive: left {dl} and right {dr} counts differ")
        if (s.velocity_left, s.velocity_right) != (0, 0):
            fail(f"requested velocity after drive_stop is {s.velocity_left}, {s.velocity_right}")
        results["encoder_counts_for_1s_at_200"] = [dl, dr]
        results["mm_driven_by_encoders"] = round(dl * MM_PER_COUNT, 1)
        # A stream of the two encoder packets: 19, 6, 43, hi, lo, 44, hi, lo, checksum every 15 ms.
        bot.SCI.write(148, (2, 43, 44))
        time.sleep(0.5)
        data = bot.SCI.ser.read(bot.SCI.ser.in_waiting or 1)
        frames = [f for f in frames_in(data) if len(f) == 6 and f[0] == 43 and f[3] == 44]
        if len(frames) < 20:
            fail(f"only {len(frames)} valid stream frames in 0.5 s ({len(data)} bytes)")
        results["stream_frames_in_0_5s"] = len(frames)
        bot.SCI.write(150, (0,))
        time.sleep(0.1)
        bot.SCI.ser.reset_input_buffer()
        del bot  # pycreate2's shutdown: stop, LEDs off, digit display blank, 173 Stop
        results["ok"] = True
    finally:
        time.sleep(0.2)
        child.terminate()
        try:
            log = child.communicate(timeout=5)[1].decode(errors="replace")
        except subprocess.TimeoutExpired:
            child.kill()
            log = ""
        os.close(slave)
    # The emulator's own log of its modes: Start, Safe, and pycreate2's closing 173 (Stop) to Off.
    for step in ("mode Off → Passive", "mode Passive → Safe", "mode Safe → Off"):
        if step not in log:
            fail(f"emss-sim did not log {step!r}", log)
    results["modes"] = [l.split("mode ", 1)[1] for l in log.splitlines() if " mode " in l]
    print(json.dumps(results, ensure_ascii=False))


if __name__ == "__main__":
    main()
