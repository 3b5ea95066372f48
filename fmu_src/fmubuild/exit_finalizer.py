"""Remove pythonfmu 0.7.0's use-after-free at process exit from its Linux library.

pythonfmu keeps the embedded interpreter's owner in a static ``std::shared_ptr<PyState>`` and
also resets that pointer in an ``__attribute__((destructor))`` (``onLibraryUnload``, which calls
the exported ``finalizePythonInterpreter``). When a host exits without ``dlclose`` -- FMPy and
libcosim both do -- glibc runs the static destructors first (``__run_exit_handlers``) and the ELF
destructors afterwards (``_dl_fini``), so ``finalizePythonInterpreter`` decrements the reference
count of an already freed control block. Depending on the heap this is silent, or the host dies
in ``free(): corrupted unsorted chunks`` after the simulation finished (seen in CI; valgrind shows
the invalid read in ``finalizePythonInterpreter`` every time).

The static destructor alone already releases the interpreter owner in both orders the library
can go away (``dlclose`` runs it through ``__cxa_finalize``, exit through the exit handlers), so
:func:`disarm_exit_finalizer` turns ``finalizePythonInterpreter`` into an immediate return.
"""
from __future__ import annotations

from pathlib import Path

from elftools.elf.elffile import ELFFile

FINALIZER_SYMBOL = "finalizePythonInterpreter"
ENDBR64 = bytes.fromhex("f30f1efa")
RET = b"\xc3"
PROLOGUE_PUSH_RBP = b"\x55"


class ExitFinalizerError(RuntimeError):
    """Raised when the library does not look like the pythonfmu 0.7.0 build this fix knows."""


def finalizer_file_offset(library: Path) -> int:
    """File offset of the first instruction of ``finalizePythonInterpreter`` in ``library``."""
    with open(library, "rb") as stream:
        elf = ELFFile(stream)
        dynsym = elf.get_section_by_name(".dynsym")
        symbols = dynsym.get_symbol_by_name(FINALIZER_SYMBOL) if dynsym else None
        if not symbols:
            raise ExitFinalizerError(f"{library.name} exports no {FINALIZER_SYMBOL}: not a pythonfmu library")
        address = symbols[0]["st_value"]
        for segment in elf.iter_segments("PT_LOAD"):
            start = segment["p_vaddr"]
            if start <= address < start + segment["p_filesz"]:
                return address - start + segment["p_offset"]
    raise ExitFinalizerError(f"{FINALIZER_SYMBOL} at {address:#x} lies in no loadable segment of {library.name}")


def disarm_exit_finalizer(library: Path) -> bool:
    """Make ``finalizePythonInterpreter`` in ``library`` return at once; True if it was changed.

    Keeps the ``endbr64`` landing pad (the function is reached through an indirect jump), replaces
    the next instruction by ``ret``. Idempotent; refuses a function whose first bytes are not the
    prologue of the pythonfmu 0.7.0 build.
    """
    library = Path(library)
    offset = finalizer_file_offset(library)
    code = bytearray(library.read_bytes())
    head = bytes(code[offset:offset + len(ENDBR64) + 1])
    if head == ENDBR64 + RET:
        return False
    if head != ENDBR64 + PROLOGUE_PUSH_RBP:
        raise ExitFinalizerError(
            f"{FINALIZER_SYMBOL} in {library.name} starts with {head.hex()}, not the pythonfmu 0.7.0 "
            f"prologue {(ENDBR64 + PROLOGUE_PUSH_RBP).hex()}: check the exit-time fix against this build"
        )
    code[offset + len(ENDBR64)] = RET[0]
    library.write_bytes(bytes(code))
    return True
