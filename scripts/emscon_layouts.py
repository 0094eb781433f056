"""Makes test/data/emscon_layouts.json from Leica's own header: the size and every field's offset of each
struct scara_cpa_ros.emscon.packets packs, and the value of each enum member it names, as a C compiler
sees them (`sizeof`, `offsetof`, with `long` a 32-bit integer, as on the Windows the header was written for).

.venv/bin/python scripts/emscon_layouts.py HEADER_DIR [--source TEXT] > test/data/emscon_layouts.json

(HEADER_DIR holds ES_C_API_Def.h and Enum.h.)

The header is not ours to commit: the table is what the tests check our layouts against.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from scara_cpa_ros.emscon.packets import ENUM_PREFIXES, MULTI_HEAD, c_name, layouts


def _program(header: Path) -> str:
    lines = ["#include <stdio.h>", "#include <stddef.h>", "#include <stdint.h>",
             "#define long int32_t  /* the header's longs are 32-bit */", f'#include "{header}"',
             "int main(void) {"]  # fmt: skip
    structs = [(layout.name, [name for name, _ in layout.fields]) for layout in layouts()]
    head = [name for name, _ in MULTI_HEAD.fields]
    structs += [("MultiMeasResultT", [*head, "data"]), ("MultiMeasResult2T", [*head, "data"])]
    for name, fields in structs:
        lines.append(f'printf("S %s %zu\\n", "{name}", sizeof(struct {name}));')
        lines += [f'printf("O %s %s %zu\\n", "{name}", "{f}", offsetof(struct {name}, {f}));' for f in fields]
    for enum in ENUM_PREFIXES:
        lines += [f'printf("E {c_name(m)} %d\\n", (int){c_name(m)});' for m in enum]
    return "\n".join([*lines, "return 0;", "}"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path, help="where ES_C_API_Def.h and Enum.h are")
    parser.add_argument("--source", default="", help="where the header came from (kept in the table)")
    args = parser.parse_args()
    header = (args.directory / "ES_C_API_Def.h").resolve()
    text = header.read_text(errors="replace")
    version = [re.search(rf"#define ES_API_{part}_VERSION\s+(\d+)", text) for part in ("MAJOR", "MINOR")]
    with tempfile.TemporaryDirectory() as work:
        source, binary = Path(work) / "layouts.c", Path(work) / "layouts"
        source.write_text(_program(header))
        subprocess.run(["gcc", "-w", "-o", str(binary), str(source)], check=True)
        output = subprocess.run([str(binary)], check=True, capture_output=True, text=True).stdout
    table: dict = {"header": "ES_C_API_Def.h", "api_version": ".".join(m.group(1) if m else "?" for m in version),
                   "source": args.source, "made_by": "gcc sizeof/offsetof, long as int32_t",
                   "structs": {}, "enums": {}}  # fmt: skip
    for line in output.splitlines():
        kind, *rest = line.split()
        if kind == "S":
            table["structs"].setdefault(rest[0], {"offsets": {}})["size"] = int(rest[1])
        elif kind == "O":
            table["structs"][rest[0]]["offsets"][rest[1]] = int(rest[2])
        else:
            table["enums"][rest[0]] = int(rest[1])
    json.dump(table, sys.stdout, indent=1, sort_keys=True)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
