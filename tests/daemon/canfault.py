#!/usr/bin/env python3
"""Fault-injected copies of a candump log of the project's CAN feeds.

The frames are those of sim-feeds/can/brakecurve.dbc (documented in
sim-feeds/can/README.md): BC_Odometry 0x100, BC_Position 0x110, BC_Brake
0x120, Intel byte order, a 4-bit rolling counter at bits 52..55 and a
CRC-8/SAE-J1850 over the id (4 bytes little-endian) and bytes 0..6 in
byte 7. A modified frame gets a correct CRC, as a sender (or an attacker
who knows the layout) would make it, so that the daemon's other checks are
what is tested.

usage: canfault.py IN.candump OUT.candump OP [ARGS]
  T is seconds after the log's first frame.
  none                              copy
  replay ID T AGE                   after every frame of ID from T insert the frame
                                    of ID sent AGE s earlier, counter = current - 1
  swap ID T                         swap the payloads of consecutive pairs of ID
                                    frames from T (resequencing)
  drop ID T N                       drop every N-th frame of ID from T (deletion)
  shift T D                         BC_Position front + D m from T
  speed T KMH                       BC_Odometry speed KMH, acceleration 0 from T
  freeze-position T                 BC_Position front held at its value at T
  clock-back T S                    every timestamp from T minus S seconds
  pressure T KPA                    BC_Brake pipe pressure KPA from T
  counter-jump ID T J               one extra ID frame at T: the last payload with
                                    counter + J (a foreign sender far ahead)
  status ID T DUR S                 status S on ID frames in [T, T + DUR)
  corrupt ID T N                    N frames of ID from T with a payload bit flipped
                                    and the CRC left as it was (corruption)
Prints key=value lines: frames=N (lines written), sent_speed_position=N,
sent_brake_pipe=N (frames of those kinds), modified=N (frames changed,
inserted or dropped).
"""
import sys

ODO, POS, BRK = 0x100, 0x110, 0x120


def crc8(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def get(v, start, n, signed=False):
    x = (v >> start) & ((1 << n) - 1)
    if signed and x & (1 << (n - 1)):
        x -= 1 << n
    return x


def put(v, start, n, x):
    x &= (1 << n) - 1
    return (v & ~(((1 << n) - 1) << start)) | (x << start)


class Frame:
    def __init__(self, line):
        t, self.iface, frame = line.split()
        self.t_us = int(t[1:-1].replace('.', ''))
        sid, data = frame.split('#')
        self.id = int(sid, 16)
        self.data = bytes.fromhex(data)

    def copy(self):
        f = Frame.__new__(Frame)
        f.t_us, f.iface, f.id, f.data = self.t_us, self.iface, self.id, self.data
        return f

    @property
    def v(self):
        return int.from_bytes(self.data, 'little')

    def set(self, v):
        b = bytearray(v.to_bytes(8, 'little'))
        b[7] = crc8(self.id.to_bytes(4, 'little') + bytes(b[:7]))
        self.data = bytes(b)

    def counter(self):
        return get(self.v, 52, 4)

    def with_counter(self, c):
        f = self.copy()
        f.set(put(self.v, 52, 4, c % 16))
        return f

    def line(self):
        return '(%d.%06d) %s %03X#%s' % (self.t_us // 1000000, self.t_us % 1000000, self.iface,
                                         self.id, self.data.hex().upper())


def main(argv):
    if len(argv) < 4:
        sys.stderr.write(__doc__)
        return 2
    frames = [Frame(l) for l in open(argv[1]) if l.strip() and not l.startswith('#')]
    op, a = argv[3], argv[4:]
    t0 = frames[0].t_us
    us = lambda s: t0 + int(round(float(s) * 1e6))
    out, modified = [], 0
    if op == 'none':
        out = frames
    elif op == 'replay':
        fid, start, age = int(a[0], 0), us(a[1]), int(round(float(a[2]) * 1e6))
        hist = []
        for f in frames:
            out.append(f)
            if f.id != fid:
                continue
            hist.append(f)
            if f.t_us >= start:
                old = [h for h in hist if h.t_us <= f.t_us - age]
                if old:
                    g = old[-1].with_counter(f.counter() - 1)
                    g.t_us = f.t_us
                    out.append(g)
                    modified += 1
    elif op == 'swap':
        fid, start = int(a[0], 0), us(a[1])
        idx = [i for i, f in enumerate(frames) if f.id == fid and f.t_us >= start]
        out = [f.copy() for f in frames]
        for i, j in zip(idx[0::2], idx[1::2]):
            out[i].data, out[j].data = frames[j].data, frames[i].data
            modified += 1
    elif op == 'drop':
        fid, start, n = int(a[0], 0), us(a[1]), int(a[2])
        k = 0
        for f in frames:
            if f.id == fid and f.t_us >= start:
                k += 1
                if k % n == 0:
                    modified += 1
                    continue
            out.append(f)
    elif op in ('shift', 'freeze-position'):
        start = us(a[0])
        held = None
        for f in frames:
            if f.id == POS and f.t_us >= start:
                g = f.copy()
                front = get(f.v, 0, 24)
                if op == 'shift':
                    front += int(round(float(a[1]) * 100))
                else:
                    held = front if held is None else held
                    front = held
                g.set(put(f.v, 0, 24, max(front, 0)))
                f = g
                modified += 1
            out.append(f)
    elif op == 'speed':
        start, v = us(a[0]), int(round(float(a[1]) / 3.6 * 1000))
        for f in frames:
            if f.id == ODO and f.t_us >= start:
                g = f.copy()
                g.set(put(put(f.v, 0, 17, v), 17, 15, 0))
                f = g
                modified += 1
            out.append(f)
    elif op == 'clock-back':
        start, back = us(a[0]), int(round(float(a[1]) * 1e6))
        for f in frames:
            if f.t_us >= start:
                f = f.copy()
                f.t_us -= back
                modified += 1
            out.append(f)
    elif op == 'pressure':
        start, p = us(a[0]), int(round(float(a[1]) * 10))
        for f in frames:
            if f.id == BRK and f.t_us >= start:
                g = f.copy()
                g.set(put(f.v, 0, 16, p))
                f = g
                modified += 1
            out.append(f)
    elif op == 'counter-jump':
        fid, start, jump = int(a[0], 0), us(a[1]), int(a[2])
        last, done = None, False
        for f in frames:
            out.append(f)
            if f.id == fid:
                last = f
            if not done and last is not None and f.t_us >= start:
                g = last.with_counter(last.counter() + jump)
                g.t_us = f.t_us
                out.append(g)
                modified, done = 1, True
    elif op == 'status':
        fid, start, end, st = int(a[0], 0), us(a[1]), us(float(a[1]) + float(a[2])), int(a[3])
        bit = {ODO: 32, POS: 48, BRK: 48}[fid]
        for f in frames:
            if f.id == fid and start <= f.t_us < end:
                g = f.copy()
                g.set(put(f.v, bit, 2, st))
                f = g
                modified += 1
            out.append(f)
    elif op == 'corrupt':
        fid, start, n = int(a[0], 0), us(a[1]), int(a[2])
        for f in frames:
            if f.id == fid and f.t_us >= start and modified < n:
                f = f.copy()
                f.data = bytes([f.data[0] ^ 1]) + f.data[1:]
                modified += 1
            out.append(f)
    else:
        sys.stderr.write('canfault.py: unknown operation %s\n' % op)
        return 2
    with open(argv[2], 'w') as o:
        for f in out:
            o.write(f.line() + '\n')
    print('frames=%d' % len(out))
    print('sent_speed_position=%d' % sum(1 for f in out if f.id in (ODO, POS)))
    print('sent_brake_pipe=%d' % sum(1 for f in out if f.id == BRK))
    print('modified=%d' % modified)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
