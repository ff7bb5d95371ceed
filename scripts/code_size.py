"""Modules over 300 lines, classes over 200 and functions over 50 (njit kernels exempt) in src/mbcbf.

python scripts/code_size.py [--max-module 300 --max-class 200 --max-function 50]; exit 1 when any is over.
"""
import argparse
import ast
import os
import sys

ROOT = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src", "mbcbf")


def is_kernel(node):
    for d in node.decorator_list:
        f = d.func if isinstance(d, ast.Call) else d
        if getattr(f, "id", getattr(f, "attr", "")) == "njit":
            return True
    return False


def oversized(max_module=300, max_class=200, max_function=50):
    out = []
    for root, _, files in os.walk(ROOT):
        for name in sorted(files):
            if not name.endswith(".py"):
                continue
            path = os.path.join(root, name)
            rel = os.path.relpath(path, os.path.dirname(ROOT))
            text = open(path).read()
            n = len(text.splitlines())
            if n > max_module:
                out.append(("module", rel, n))
            for node in ast.walk(ast.parse(text)):
                size = (node.end_lineno or node.lineno) - node.lineno + 1 if hasattr(node, "end_lineno") else 0
                if isinstance(node, ast.ClassDef) and size > max_class:
                    out.append(("class", f"{rel}:{node.name}", size))
                elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and size > max_function \
                        and not is_kernel(node):
                    out.append(("function", f"{rel}:{node.name}", size))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--max-module", type=int, default=300)
    ap.add_argument("--max-class", type=int, default=200)
    ap.add_argument("--max-function", type=int, default=50)
    a = ap.parse_args(argv)
    found = oversized(a.max_module, a.max_class, a.max_function)
    for kind, where, n in found:
        print(f"{kind:8s} {n:5d} lines  {where}")
    print(f"{len(found)} over the limits")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
