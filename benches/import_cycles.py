#!/usr/bin/env python3
"""Import cycles between the files of a Rust source folder (default crates/cli/src).

A file depends on another when it names a path into it (`crate::a::b`,
`magfix_cli::a`, `super::x`, also inside `use crate::{a, b::c}`); a path is
resolved to the deepest file module it reaches. A module declaring its
submodules (`mod x;`) is not a dependency. `super::` inside an inline module
(the tests) names the file itself. The crate roots (lib.rs, main.rs), which
declare every module, are left out. Prints every cycle (strongly connected set
of files) and exits 1 when there is one.
"""
import os
import re
import sys

src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    os.path.dirname(os.path.abspath(__file__)), '..', 'crates', 'cli', 'src')
files = {}
for dp, _, fs in os.walk(src):
    for f in fs:
        if f.endswith('.rs'):
            rel = os.path.relpath(os.path.join(dp, f), src)
            parts = tuple(rel[:-3].split(os.sep))
            if parts[-1] == 'mod':
                parts = parts[:-1]
            if parts in (('lib',), ('main',)):
                parts = ()
            files.setdefault(parts, []).append(rel)


def resolve(path):
    """The deepest file module that a module path reaches."""
    path = tuple(path)
    while path and path not in files:
        path = path[:-1]
    return path


def expand(prefix, body):
    """Paths of a `use` tree body like `{a, b::{c, d}, e as f}` under prefix."""
    out, depth, cur = [], 0, ''
    for ch in body + ',':
        if ch == '{':
            depth += 1
        elif ch == '}':
            depth -= 1
        if ch == ',' and depth == 0:
            cur = cur.strip()
            if cur:
                m = re.match(r'([A-Za-z_][\w:]*?)(?:::\{(.*)\})?$', cur, re.S)
                if m:
                    head = [p for p in m.group(1).split('::') if p and p != 'self']
                    if m.group(2) is not None:
                        out += expand(prefix + head, m.group(2))
                    else:
                        out.append(prefix + head)
            cur = ''
        else:
            cur += ch
    return out


deps = {m: set() for m in files}
for mod, rels in files.items():
    for rel in rels:
        text = open(os.path.join(src, rel), encoding='utf-8').read()
        text = re.sub(r'//[^\n]*', '', text)
        # everything after the first inline module (tests) resolves super:: to the file
        inline = re.search(r'^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+\w+\s*\{', text, re.M)
        cut = inline.start() if inline else len(text)
        paths = []
        for part, in_inline in ((text[:cut], False), (text[cut:], True)):
            base_super = mod if in_inline else mod[:-1]
            for m in re.finditer(r'\b(crate|magfix_cli|super)((?:::[A-Za-z_]\w*)*)(::\{|::\*)?', part):
                root = list(mod[:0]) if m.group(1) != 'super' else list(base_super)
                segs = [s for s in m.group(2).split('::') if s]
                if not segs and not m.group(3):
                    continue
                while segs and segs[0] == 'super':
                    root = root[:-1]
                    segs = segs[1:]
                if m.group(3) == '::{':
                    depth, i = 1, m.end()
                    while depth and i < len(part):
                        depth += {'{': 1, '}': -1}.get(part[i], 0)
                        i += 1
                    paths += expand(root + segs, part[m.end():i - 1])
                else:
                    paths.append(root + segs)
        # paths relative to this module: its declared submodules (`mod x;` then `x::…`)
        for sub in re.findall(r'^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(\w+)\s*;', text, re.M):
            for m in re.finditer(r'(?<![\w:])' + sub + r'((?:::[A-Za-z_]\w*)+|::\{)', text):
                segs = [sub] + [s for s in m.group(1).split('::') if s and s != '{']
                if m.group(1) == '::{':
                    depth, i = 1, m.end()
                    while depth and i < len(text):
                        depth += {'{': 1, '}': -1}.get(text[i], 0)
                        i += 1
                    paths += expand(list(mod) + segs, text[m.end():i - 1])
                else:
                    paths.append(list(mod) + segs)
        for p in paths:
            target = resolve(p)
            if target != mod and target != ():
                deps[mod].add(target)

# Tarjan's strongly connected components
index, low, stack, on, sccs, counter = {}, {}, [], set(), [], [0]
def visit(v):
    index[v] = low[v] = counter[0]
    counter[0] += 1
    stack.append(v)
    on.add(v)
    for w in sorted(deps[v]):
        if w not in index:
            visit(w)
            low[v] = min(low[v], low[w])
        elif w in on:
            low[v] = min(low[v], index[w])
    if low[v] == index[v]:
        comp = []
        while True:
            w = stack.pop()
            on.discard(w)
            comp.append(w)
            if w == v:
                break
        if len(comp) > 1:
            sccs.append(comp)
sys.setrecursionlimit(10000)
for v in sorted(files):
    if v not in index:
        visit(v)

name = lambda m: '/'.join(files[m]) if m else 'lib.rs/main.rs'
for comp in sccs:
    comp = sorted(comp)
    edges = [f'{name(a)} -> {name(b)}' for a in comp for b in sorted(deps[a]) if b in comp]
    print('import cycle: ' + '; '.join(edges))
sys.exit(1 if sccs else 0)
