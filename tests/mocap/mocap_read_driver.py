"""Read C3D files in a child process and report how each read ended (one line per file).

Usage: python mocap_read_driver.py LIST_FILE [MEMORY_LIMIT_BYTES]

LIST_FILE holds one path per line. For each, prints ``START<TAB>path`` before reading (so the
parent can name the file that killed the process) and then one of ``OK<TAB>path<TAB>n_frames``,
``INPUTERROR<TAB>path<TAB>message`` or ``OTHER<TAB>path<TAB>type: message``. The address-space
limit makes any allocation of what a corrupted count claims fail loudly (as ``OTHER``).
"""

from __future__ import annotations

import sys


def main() -> int:
    list_file = sys.argv[1]
    if len(sys.argv) > 2:
        import resource

        limit = int(sys.argv[2])
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    from dmpbank.errors import InputError
    from dmpbank.mocap import read_c3d

    with open(list_file, encoding="utf-8") as fh:
        paths = [line.rstrip("\n") for line in fh if line.strip()]
    for path in paths:
        print(f"START\t{path}", flush=True)
        try:
            rec = read_c3d(path)
        except InputError as exc:
            message = str(exc).replace("\n", " ")
            print(f"INPUTERROR\t{path}\t{message}", flush=True)
        except BaseException as exc:  # reported to the parent, which fails the test
            message = f"{type(exc).__name__}: {exc}".replace("\n", " ")
            print(f"OTHER\t{path}\t{message}", flush=True)
        else:
            print(f"OK\t{path}\t{rec.n_frames}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
