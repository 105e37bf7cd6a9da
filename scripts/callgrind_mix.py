#!/usr/bin/env python3
"""Executed instructions per covered pixel, by function and by kind: a callgrind file in, a mix out.

usage: callgrind_mix.py CALLGRIND_OUT BINARY FRAMES COVERED_PX FUNCTION...
  CALLGRIND_OUT from `valgrind --tool=callgrind --dump-instr=yes BINARY ...` (each instruction's
  own count), BINARY the profiled program (its `objdump -d` names each address's mnemonic),
  FRAMES and COVERED_PX divide the counts; FUNCTION: a suffix of a function's name
  (e.g. 'PhongLanes::pixels_avx2'). Self cost only (callees are not included).
"""
import re, subprocess, sys, collections
cg, binary, frames, pixels = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
funcs = sys.argv[5:]
names = {}
cost = collections.defaultdict(lambda: collections.Counter())  # fn -> addr -> Ir
fn = None; last_i = 0; last_l = 0; skip = False
def pos(tok, last):
    if tok == '*': return last
    if tok.startswith('+'): return last + int(tok[1:], 0)
    if tok.startswith('-'): return last - int(tok[1:], 0)
    return int(tok, 0)
for line in open(cg):
    line = line.rstrip('\n')
    if not line: continue
    m = re.match(r'^(fn|cfn|fl|fi|fe|ob|cob|cfi|cfl)=\((\d+)\)(?: (.*))?$', line)
    if m:
        k, i, n = m.groups()
        if n: names[(k in ('fn','cfn')), i] = n
        if k == 'fn': fn = names[(True, i)]
        continue
    if line.startswith('calls='):
        skip = True; continue
    if line[0] in '0123456789+-*' :
        parts = line.split()
        a = pos(parts[0], last_i); last_i = a
        if len(parts) > 1: last_l = pos(parts[1], last_l)
        if skip: skip = False; continue
        if len(parts) > 2 and fn: cost[fn][a] += int(parts[2])
dis = subprocess.run(['objdump', '-d', '--no-show-raw-insn', '-M', 'att', binary], capture_output=True, text=True).stdout
mn = {}
for l in dis.splitlines():
    m = re.match(r'^\s+([0-9a-f]+):\s+(\S+)', l)
    if m: mn[int(m.group(1), 16)] = m.group(2)
for want in funcs:
    hits = [f for f in cost if f == want or f.endswith(want)]
    if not hits: print(want, 'not found'); continue
    total = collections.Counter()
    for f in hits:
        for a, c in cost[f].items(): total[a] += c
    # valgrind's load base: the offset that makes most addresses land on instructions
    best = None
    for base in (0, 0x108000, 0x400000, 0x4000000):
        ok = sum(1 for a in total if (a - base) in mn)
        if best is None or ok > best[0]: best = (ok, base)
    base = best[1]
    mix = collections.Counter(); allc = 0
    for a, c in total.items():
        mix[mn.get(a - base, '?')] += c; allc += c
    per = frames * pixels
    print(f'== {want}: {allc / per:.1f} instructions per covered pixel (self, base {base:#x})')
    cls = collections.Counter()
    for k, c in mix.items():
        kind = ('div/sqrt' if re.match(r'v?(div|sqrt)', k) else
                'fp arith' if re.match(r'v(add|sub|mul|min|max|round|fmadd|fmsub)[sp]d|v?(add|sub|mul|min|max|round)s[d]', k) else
                'fp compare/logic/blend' if re.match(r'v(cmp|and|andn|or|xor|blend|blendv)[a-z]*', k) else
                'loads/stores/moves' if re.match(r'v?mov|vbroadcast|vperm|vinsert|vextract|vunpck|vshuf|lea|push|pop', k) else 'other')
        cls[kind] += c
    print('   ', ', '.join(f'{k} {v / per:.1f}' for k, v in cls.most_common()))
    print('   ', ', '.join(f'{k} {v / per:.2f}' for k, v in mix.most_common(25)))
