#!/usr/bin/env python3
"""Public items of the library crates whose rustdoc has no example.

The standard: every public item has rustdoc with a runnable example. This
lists each `pub` function, method, struct, enum, trait, type alias, const,
static and module (`pub mod x;` with its file's `//!` docs, or an inline
`pub mod x { ... }`) whose doc comment holds no code block that rustdoc
runs (a `text`, `ignore`, `no_run` or `compile_fail` block does not count). Not listed: `pub(crate)`/`pub(super)` items, `pub use`
re-exports (documented where they are defined), struct fields and enum
variants (documented, not exemplified), items under `#[doc(hidden)]`, trait
impls' methods (not `pub`), and `#[cfg(test)]` items and modules. The
binary's own modules (crates/cli/src/main.rs's) and the Python extension are
not library API and are not read. Whether a `pub` item is reachable is left
to rustc (`#![warn(unreachable_pub)]` in the crates).

    benches/doc_examples.py [DIR ...]   # default: src and crates/*/src
    benches/doc_examples.py --self-test
Prints `path:line: kind name` per item and a count; exits 1 when any is
listed.
"""
import glob
import os
import re
import sys
import tempfile

ITEM = re.compile(
    r'^\s*pub\s+(?:(?:const|async|unsafe|extern\s+"[^"]*")\s+)*'
    r'(fn|struct|enum|trait|type|const|static|mod|union)\s+([A-Za-z_][A-Za-z0-9_]*)'
)
# `pub const fn` is a fn: the qualifiers loop above eats `const ` only when a
# keyword follows, so check the fn form first.
CONST_FN = re.compile(r'^\s*pub\s+(?:const\s+)?(?:async\s+)?(?:unsafe\s+)?fn\s+([A-Za-z_][A-Za-z0-9_]*)')

# Modules of crates/cli/src that belong to the binary (main.rs declares them).
BIN_MODULES = {'args.rs', 'commands.rs', 'reference.rs', 'simulate.rs', 'survey_cmd.rs',
               'terminal.rs', 'main.rs'}


def strip_code(line):
    """The line without string/char literals and comments (for brace counting)."""
    line = re.sub(r'"(?:\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(?:\\.|[^'\\])'", "''", line)
    return line.split('//', 1)[0]


# Code blocks rustdoc runs: no language, or rust, with these attributes.
RUN_ATTRS = {'', 'rust', 'should_panic', 'edition2015', 'edition2018', 'edition2021', 'edition2024'}


def has_example(doc_lines):
    """Whether the doc lines open a code block that rustdoc runs (not
    `text`, `ignore`, `no_run` or `compile_fail`, which show code without
    running it)."""
    inside = False
    for l in doc_lines:
        t = l.lstrip().lstrip('/!').lstrip()
        if not t.startswith('```'):
            continue
        if inside:
            inside = False
            continue
        inside = True
        attrs = {a.strip() for a in t[3:].split(',')}
        if attrs <= RUN_ATTRS:
            return True
    return False


def module_doc_has_example(path):
    """Whether the file's inner docs (`//!`) hold a code block."""
    try:
        with open(path, encoding='utf-8') as f:
            inner = [l for l in f if l.lstrip().startswith('//!')]
    except OSError:
        return False
    return has_example(inner)


def module_file(path, name):
    d = os.path.dirname(path)
    base = os.path.basename(path)
    if base not in ('lib.rs', 'mod.rs', 'main.rs'):
        d = os.path.join(d, base[:-3])
    for cand in (os.path.join(d, name + '.rs'), os.path.join(d, name, 'mod.rs')):
        if os.path.exists(cand):
            return cand
    return None


def scan(path):
    """(line, kind, name) of the file's public items without an example."""
    with open(path, encoding='utf-8') as f:
        lines = f.read().split('\n')
    missing = []
    doc = []          # doc lines of the item being approached
    attrs = []        # attributes of the item being approached
    skip_depth = None  # brace depth at which a skipped block ends
    depth = 0
    pending_skip = False
    attr_open = 0      # unclosed `[` of an attribute spanning lines
    for i, raw in enumerate(lines, 1):
        s = raw.strip()
        code = strip_code(raw)
        opens, closes = code.count('{'), code.count('}')
        if attr_open > 0 and skip_depth is None:
            attr_open += code.count('[') - code.count(']')
            depth += opens - closes
            continue
        if skip_depth is not None:
            depth += opens - closes
            if depth <= skip_depth:
                skip_depth = None
            continue
        if s.startswith('///') or s.startswith('#[doc ') or s.startswith('#[doc='):
            doc.append(s)
            depth += opens - closes
            continue
        if s.startswith('#['):
            attrs.append(s)
            attr_open = max(0, code.count('[') - code.count(']'))
            if s.startswith('#[cfg(test)]') or s.startswith('#[doc(hidden)]'):
                pending_skip = True
            depth += opens - closes
            continue
        if s == '' or s.startswith('//'):
            if s == '':
                doc, attrs, pending_skip = [], [], False
            continue
        if pending_skip:
            # Skip the whole item (its block when it opens one).
            if opens > closes:
                skip_depth = depth
                depth += opens - closes
            elif not s.endswith(';') and not s.endswith(',') and opens == 0:
                # The item's header continues: skip from the line that opens.
                skip_depth = depth
            doc, attrs, pending_skip = [], [], False
            continue
        m = CONST_FN.match(raw)
        kind, name = ('fn', m.group(1)) if m else (None, None)
        if not m:
            m = ITEM.match(raw)
            if m:
                kind, name = m.group(1), m.group(2)
        if kind:
            if kind == 'mod' and code.rstrip().endswith(';'):
                target = module_file(path, name)
                ok = has_example(doc) or (target and module_doc_has_example(target))
            elif kind == 'mod':
                # Inline module: its `//!` lines follow the opening brace.
                inner = []
                for l in lines[i:]:
                    if l.strip().startswith('//!'):
                        inner.append(l)
                    elif l.strip():
                        break
                ok = has_example(doc) or has_example(inner)
            else:
                ok = has_example(doc)
            if not ok:
                missing.append((i, kind, name))
        depth += opens - closes
        doc, attrs = [], []
    return missing


def rust_files(root):
    out = []
    for dirpath, _, files in os.walk(root):
        for fn in sorted(files):
            if not fn.endswith('.rs'):
                continue
            p = os.path.join(dirpath, fn)
            rel = os.path.relpath(p, root)
            if root.rstrip('/').endswith('crates/cli/src') and rel in BIN_MODULES:
                continue
            if fn == 'tests.rs' or fn.endswith('_tests.rs'):
                continue
            out.append(p)
    return sorted(out)


def run(dirs):
    total = []
    for d in dirs:
        for p in rust_files(d):
            for line, kind, name in scan(p):
                total.append((p, line, kind, name))
    return total


SELF_TEST = {
    'lib.rs': '//! Crate.\n\npub mod a;\nmod b;\n\n/// Documented.\n///\n/// ```\n/// assert!(true);\n/// ```\npub fn good() {}\n\n/// No example.\npub fn bad() {}\n\npub(crate) fn internal() {}\n\n/// Struct without.\n#[derive(Debug)]\npub struct S {\n    /// Field.\n    pub x: f64,\n}\n\nimpl S {\n    /// ```\n    /// let _s = 1;\n    /// ```\n    pub const fn ok(&self) -> f64 { self.x }\n    /// Method without.\n    pub fn nope(&self) {}\n}\n\n#[cfg(test)]\nmod tests {\n    pub fn in_test() { let s = "{"; }\n}\n\n#[doc(hidden)]\npub mod hidden {\n    pub fn f() {}\n}\n\n/// A const.\npub const C: f64 = 1.0;\n\n/// Only text.\n///\n/// ```text\n/// a = b\n/// ```\npub fn shown() {}\n\n/// Not run.\n///\n/// ```no_run\n/// loop {}\n/// ```\npub fn not_run() {}\n\n/// Text, then a run one.\n///\n/// ```text\n/// x\n/// ```\n///\n/// ```rust\n/// assert!(true);\n/// ```\npub fn both() {}\n\n/// Error with a long message.\n///\n/// ```\n/// assert!(true);\n/// ```\n#[derive(Debug)]\n#[error(\n    \"a [long] message {x}\"\n)]\npub struct LongAttr;\n',
    'a.rs': '//! Module a, no example.\n\n/// ```\n/// assert_eq!(1, 1);\n/// ```\npub struct A;\n',
}
SELF_EXPECT = [('lib.rs', 'mod', 'a'), ('lib.rs', 'fn', 'bad'), ('lib.rs', 'struct', 'S'),
               ('lib.rs', 'fn', 'nope'), ('lib.rs', 'const', 'C'),
               ('lib.rs', 'fn', 'shown'), ('lib.rs', 'fn', 'not_run')]


def self_test():
    with tempfile.TemporaryDirectory() as d:
        for name, text in SELF_TEST.items():
            with open(os.path.join(d, name), 'w', encoding='utf-8') as f:
                f.write(text)
        got = [(os.path.basename(p), k, n) for p, _, k, n in run([d])]
    if sorted(got) != sorted(SELF_EXPECT):
        print('self-test failed:\n  got      %s\n  expected %s' % (sorted(got), sorted(SELF_EXPECT)))
        return 1
    print('self-test passed (%d items found as expected)' % len(SELF_EXPECT))
    return 0


def main(argv):
    if argv[1:] == ['--self-test']:
        return self_test()
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
    dirs = argv[1:] or [os.path.join(root, 'src')] + sorted(glob.glob(os.path.join(root, 'crates', '*', 'src')))
    missing = run(dirs)
    for p, line, kind, name in missing:
        print('%s:%d: %s %s' % (os.path.relpath(p, root), line, kind, name))
    print('%d public item(s) without an example' % len(missing))
    return 1 if missing else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
