"""The integrity checksum of a model file (``checksum`` in its metadata).

safetensors checks a file's structure but not its bytes, so a damaged
tensor would load. The checksum is ``sha256:<hex>`` of everything else the
file says, in this order (``crates/predictor/src/checksum.rs`` computes the
same and refuses a file whose content does not match):

1. each other metadata entry, by key: ``len(key) key len(value) value``;
2. each tensor, by name: ``len(name) name len(dtype) dtype ndim dims... begin end``;
3. the tensor data, every byte after the header.

Lengths and numbers are little-endian u64, strings UTF-8; the header must
be its JSON object followed by nothing but spaces.

``python -m telehand_train.checksum --stamp FILE...`` adds the checksum to
files exported before it existed (the tensors are rewritten unchanged);
``python -m telehand_train.checksum FILE...`` checks files.
"""

from __future__ import annotations

import hashlib
import json
import struct
from pathlib import Path

KEY = "checksum"


def _split(data: bytes, origin: str) -> tuple[dict, bytes]:
    if len(data) < 8:
        raise ValueError(f"{origin}: shorter than its header length")
    (n,) = struct.unpack("<Q", data[:8])
    if 8 + n > len(data):
        raise ValueError(f"{origin}: header cut short")
    text = data[8 : 8 + n].rstrip(b" ")
    if not text.endswith(b"}"):
        raise ValueError(f"{origin}: the header does not end in its JSON object and space padding")
    try:
        header = json.loads(text)
    except ValueError as e:  # bad JSON or bad UTF-8
        raise ValueError(f"{origin}: header: {e}") from e
    if not isinstance(header, dict):
        raise ValueError(f"{origin}: header is not a JSON object")
    return header, data[8 + n :]


def content_checksum(data: bytes, origin: str = "<bytes>") -> str:
    """The checksum of a safetensors file's bytes; ``ValueError`` naming ``origin`` if it has none."""
    header, tensor_data = _split(data, origin)
    try:
        return _digest(header, tensor_data)
    except (KeyError, TypeError, AttributeError) as e:
        raise ValueError(f"{origin}: not a safetensors header: {e!r}") from e


def _digest(header: dict, tensor_data: bytes) -> str:
    h = hashlib.sha256()

    def put(s: str) -> None:
        b = s.encode()
        h.update(struct.pack("<Q", len(b)))
        h.update(b)

    for k, v in sorted(header.get("__metadata__", {}).items()):
        if k != KEY:
            put(k)
            put(v)
    for name in sorted(k for k in header if k != "__metadata__"):
        info = header[name]
        put(name)
        put(info["dtype"])
        h.update(struct.pack("<Q", len(info["shape"])))
        for x in [*info["shape"], *info["data_offsets"]]:
            h.update(struct.pack("<Q", x))
    h.update(tensor_data)
    return "sha256:" + h.hexdigest()


def verify(path: str | Path) -> str:
    """Raises ``ValueError`` naming ``path`` unless its checksum matches; returns it."""
    data = Path(path).read_bytes()
    header, _ = _split(data, str(path))
    expected = header.get("__metadata__", {}).get(KEY)
    if expected is None:
        raise ValueError(f"{path}: no {KEY} in the metadata (stamp it: python -m telehand_train.checksum --stamp)")
    found = content_checksum(data, str(path))
    if found != expected:
        raise ValueError(f"{path}: checksum mismatch: the metadata says {expected}, the content hashes to {found}")
    return found


def stamp(path: str | Path) -> str:
    """Writes the checksum into ``path``'s metadata; the tensors are written back unchanged."""
    from safetensors.numpy import load_file, save_file

    path = Path(path)
    data = path.read_bytes()
    header, _ = _split(data, str(path))
    meta = {k: v for k, v in header.get("__metadata__", {}).items() if k != KEY}
    tensors = load_file(str(path))
    tmp = path.with_name(path.name + ".stamping")
    save_file(tensors, str(tmp), metadata=meta)
    meta[KEY] = content_checksum(tmp.read_bytes(), str(tmp))
    save_file(tensors, str(tmp), metadata=meta)
    verify(tmp)  # the layout does not depend on the metadata: the checksum holds
    tmp.replace(path)
    return meta[KEY]


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description="check (or --stamp) the checksum of model files")
    ap.add_argument("files", nargs="+", type=Path)
    ap.add_argument("--stamp", action="store_true", help="write the checksum into each file")
    a = ap.parse_args()
    for f in a.files:
        print(f, stamp(f) if a.stamp else verify(f))


if __name__ == "__main__":
    main()
