#!/usr/bin/env python3
"""Import cycles between the files of a Rust source folder (default crates/cli/src).

A file depends on another when it names a path into it (`crate::a::b`,
`<crate name>::a`, `super::x`, also inside `use crate::{a, b::c}`); a path is
resolved to the deepest file module it reaches. A name that a module imports
(`use x::Name`, `pub use x::{Name, Other as O}`, `pub use x::*`) is followed
to the file that defines it, so `crate::Name` through lib.rs's re-export, or
`super::Name` through a mod.rs's, counts as a dependency on the file that
defines Name, not on lib.rs or the mod.rs. A module declaring its submodules
(`mod x;`) is not a dependency. A file's `#[cfg(test)]` modules are left
out (a unit test may well call the crate's entry points); `super::` inside
another inline module names the file itself. The crate roots (lib.rs, main.rs), which declare every
module, are not part of any cycle. Prints every cycle (strongly connected set
of files) and exits 1 when there is one.

    benches/import_cycles.py [SRC_DIR]
    benches/import_cycles.py --self-test   # the script on small made-up crates
"""
import os
import re
import subprocess
import sys
import tempfile

# Made-up crates: (name, {path: text}, the cycles the script must print).
SELF_TESTS = [
    ('a cycle through lib.rs re-exports',
     {'lib.rs': 'mod a;\nmod b;\npub use a::X;\npub use b::Y;\n',
      'a.rs': 'pub struct X;\npub fn f(_: crate::Y) {}\n',
      'b.rs': 'use crate::X;\npub struct Y(X);\n'},
     ['import cycle: a.rs -> b.rs; b.rs -> a.rs']),
    ('a cycle through the crate\'s own name, an alias and a glob',
     {'lib.rs': 'mod a;\nmod b;\npub use a::*;\npub use b::Y as Z;\n',
      'a.rs': 'pub struct X;\npub fn f(_: demo_crate::Z) {}\n',
      'b.rs': 'use crate::{X as W};\npub struct Y(W);\n'},
     ['import cycle: a.rs -> b.rs; b.rs -> a.rs']),
    ('a cycle through a mod.rs re-export (super::Name)',
     {'lib.rs': 'mod m;\n',
      'm/mod.rs': 'mod p;\nmod q;\npub use p::P;\n',
      'm/p.rs': 'use super::q::Q;\npub struct P(Q);\n',
      'm/q.rs': 'use super::P;\npub struct Q;\nfn f(_: P) {}\n'},
     ['import cycle: m/p.rs -> m/q.rs; m/q.rs -> m/p.rs']),
    ('no cycle: a unit test calling the crate\'s entry point, a re-export used one way',
     {'lib.rs': 'mod a;\nmod b;\npub use a::run;\npub use b::B;\n',
      'a.rs': 'use crate::B;\npub fn run(_: B) {}\n',
      'b.rs': 'pub struct B;\n#[cfg(test)]\nmod tests {\n    use crate::run;\n}\n'},
     []),
]


def self_test():
    failed = 0
    for name, tree, want in SELF_TESTS:
        with tempfile.TemporaryDirectory() as d:
            open(os.path.join(d, 'Cargo.toml'), 'w').write('[package]\nname = "demo-crate"\n')
            for path, text in tree.items():
                full = os.path.join(d, 'src', path)
                os.makedirs(os.path.dirname(full), exist_ok=True)
                open(full, 'w').write(text)
            r = subprocess.run([sys.executable, os.path.abspath(__file__), os.path.join(d, 'src')],
                               capture_output=True, text=True)
            got = r.stdout.splitlines()
            ok = got == want and r.returncode == (1 if want else 0)
            failed += not ok
            print(f"{'ok' if ok else 'FAILED'}: {name}" + ('' if ok else f': got {got} (exit {r.returncode}), want {want}'))
    sys.exit(1 if failed else 0)


if sys.argv[1:] == ['--self-test']:
    self_test()

src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    os.path.dirname(os.path.abspath(__file__)), '..', 'crates', 'cli', 'src')


def crate_name(src):
    """The crate's own name (`[lib] name` or `[package] name`, `-` as `_`)."""
    toml = os.path.join(src, '..', 'Cargo.toml')
    name, section = None, None
    try:
        lines = open(toml, encoding='utf-8').read().splitlines()
    except OSError:
        return None
    for line in lines:
        s = re.match(r'\s*\[([^\]]+)\]', line)
        if s:
            section = s.group(1).strip()
            continue
        m = re.match(r'\s*name\s*=\s*"([^"]+)"', line)
        if m and section == 'lib':
            return m.group(1).replace('-', '_')
        if m and section == 'package' and name is None:
            name = m.group(1)
    return name.replace('-', '_') if name else None


CRATE = crate_name(src)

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


def split_top(body):
    """The comma-separated items of a `use` tree body, braces kept."""
    out, depth, cur = [], 0, ''
    for ch in body + ',':
        if ch == '{':
            depth += 1
        elif ch == '}':
            depth -= 1
        if ch == ',' and depth == 0:
            if cur.strip():
                out.append(cur.strip())
            cur = ''
        else:
            cur += ch
    return out


def use_tree(prefix, body):
    """(path, bound name) of each leaf of a `use` tree body under prefix.

    `a::b as c` binds c, `a::{self, d}` binds a and d, `a::*` binds '*'
    (a glob of a)."""
    out = []
    for item in split_top(body):
        item = ' '.join(item.split())
        m = re.match(r'^((?:[A-Za-z_]\w*\s*::\s*)*)(\{.*\}|\*|[A-Za-z_]\w*)(?:\s+as\s+(\w+))?$',
                     item, re.S)
        if not m:
            continue
        head = [p.strip() for p in m.group(1).split('::') if p.strip()]
        leaf, alias = m.group(2), m.group(3)
        if leaf.startswith('{'):
            out += use_tree(prefix + head, leaf[1:-1])
        elif leaf == '*':
            out.append((prefix + head, '*'))
        elif leaf == 'self':
            if prefix + head:
                out.append((prefix + head, alias or (prefix + head)[-1]))
        else:
            out.append((prefix + head + [leaf], alias or leaf))
    return out


def strip_comments(text):
    """The text without comments and without its `#[cfg(test)]` modules."""
    text = re.sub(r'//[^\n]*', '', text)
    out, pos = [], 0
    for m in re.finditer(r'#\[cfg\(test\)\]\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+\w+\s*\{', text):
        if m.start() < pos:
            continue
        depth, i = 1, m.end()
        while depth and i < len(text):
            depth += {'{': 1, '}': -1}.get(text[i], 0)
            i += 1
        out.append(text[pos:m.start()])
        pos = i
    return ''.join(out) + text[pos:]


def top_part(text):
    """The file's text before its first inline module (the tests)."""
    inline = re.search(r'^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+\w+\s*\{', text, re.M)
    return text[:inline.start()] if inline else text


texts = {}
submods = {}
for mod, rels in files.items():
    texts[mod] = [strip_comments(open(os.path.join(src, r), encoding='utf-8').read()) for r in rels]
    submods[mod] = set()
    for t in texts[mod]:
        submods[mod].update(re.findall(r'^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(\w+)\s*;', t, re.M))


def absolute(mod, segs, in_inline=False):
    """A path written in module mod as a path from the crate root, or None
    when it leaves the crate (another crate, a prelude or local name)."""
    segs = list(segs)
    if not segs:
        return None
    first = segs[0]
    if first == 'crate' or (CRATE and first == CRATE):
        root, segs = [], segs[1:]
    elif first == 'self':
        root, segs = list(mod), segs[1:]
    elif first == 'super':
        root = list(mod) if in_inline else list(mod[:-1])
        segs = segs[1:]
        while segs and segs[0] == 'super':
            root = root[:-1]
            segs = segs[1:]
    elif first in submods.get(tuple(mod), ()):
        root = list(mod)
    else:
        return None
    return root + segs


# Names each file module imports (at its top level): name -> crate path,
# and the modules it glob-imports.
imports = {m: {} for m in files}
globs = {m: [] for m in files}
for mod in files:
    for t in texts[mod]:
        for m in re.finditer(r'^\s*(?:pub(?:\([^)]*\))?\s+)?use\s+([^;]+);', top_part(t), re.M):
            for path, bound in use_tree([], m.group(1)):
                target = absolute(mod, path)
                if target is None:
                    continue
                if bound == '*':
                    globs[mod].append(target)
                else:
                    imports[mod][bound] = target

ITEM = r'^\s*pub(?:\([^)]*\))?\s+(?:(?:unsafe|async|const|extern\s+"[^"]*")\s+)*' \
       r'(?:struct|enum|union|fn|trait|type|const|static|mod|macro)\s+{}\b'


def defines(mod, name):
    return any(re.search(ITEM.format(re.escape(name)), top_part(t), re.M) for t in texts[mod])


def resolve(path, depth=0):
    """The file module that defines what a crate path names: the deepest
    file module it reaches, following imported names to where they are
    defined."""
    path = tuple(path)
    cur = ()
    for i, seg in enumerate(path):
        nxt = cur + (seg,)
        if nxt in files:
            cur = nxt
            continue
        if depth < 20 and not defines(cur, seg):
            if seg in imports[cur]:
                return resolve(imports[cur][seg] + list(path[i + 1:]), depth + 1)
            for g in globs[cur]:
                gm = resolve(g, depth + 1)
                if gm != cur and (defines(gm, seg) or seg in imports[gm]):
                    return resolve(list(g) + list(path[i:]), depth + 1)
        return cur
    return cur


deps = {m: set() for m in files}
for mod in files:
    for text in texts[mod]:
        top = top_part(text)
        cut = len(top)
        paths = []
        roots = 'crate|super' + ('|' + CRATE if CRATE else '')
        for part, in_inline in ((text[:cut], False), (text[cut:], True)):
            for m in re.finditer(r'\b(' + roots + r')((?:::[A-Za-z_]\w*)*)(::\{|::\*)?', part):
                segs = [m.group(1)] + [s for s in m.group(2).split('::') if s]
                if len(segs) == 1 and not m.group(3):
                    continue
                if m.group(3) == '::{':
                    depth, i = 1, m.end()
                    while depth and i < len(part):
                        depth += {'{': 1, '}': -1}.get(part[i], 0)
                        i += 1
                    for p, _ in use_tree(segs, part[m.end():i - 1]):
                        paths.append(absolute(mod, p, in_inline))
                else:
                    paths.append(absolute(mod, segs, in_inline))
        # paths relative to this module: its declared submodules (`mod x;` then `x::…`)
        for sub in submods[mod]:
            for m in re.finditer(r'(?<![\w:])' + sub + r'((?:::[A-Za-z_]\w*)+|::\{)', text):
                segs = [sub] + [s for s in m.group(1).split('::') if s and s != '{']
                if m.group(1) == '::{':
                    depth, i = 1, m.end()
                    while depth and i < len(text):
                        depth += {'{': 1, '}': -1}.get(text[i], 0)
                        i += 1
                    paths += [list(mod) + p for p, _ in use_tree(segs, text[m.end():i - 1])]
                else:
                    paths.append(list(mod) + segs)
        for p in paths:
            if p is None:
                continue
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
if os.environ.get('IMPORT_CYCLES_DEBUG'):
    for m in sorted(deps):
        print(name(m), '->', ', '.join(sorted(name(d) for d in deps[m])), file=sys.stderr)
sys.exit(1 if sccs else 0)
