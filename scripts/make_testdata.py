#!/usr/bin/env python3
"""Write the repository's testdata/ from the team's full reference set (../shared/testdata).

The always-run fidelity tests read testdata/ (in the repository, so that a fresh
clone passes on its own); the full set stays the source. This script copies the
files those tests read and trims the one file they read only in part, so that the
copy can be checked and regenerated:

  python3 scripts/make_testdata.py ../shared/testdata testdata

Copied unchanged: superpoint/image{1,2}.png as images/image{1,2}.png (the two test images),
xfeat/{dense_image1_ort,dense_image2_ort,sparse}.safetensors,
lighterglue/outputs.safetensors.
Trimmed: lighterglue/intermediates.safetensors keeps desc{0,1}_after_layer{0,2}
and rows 0-127 of the PyTorch log-assignment (as `log_assignment_rows0to127_torch`).
Not copied: lighterglue/inputs.safetensors (it is the first 1024 rows of
xfeat/sparse.safetensors, which the tests take from there), the LighterGlue
weights (they ship as models/lighterglue/lighterglue_L3.safetensors), the
SuperPoint tensors (from non-redistributable weights) and the random-weight
LightGlue / SuperGlue references (14 MB and 7.5 MB; they stay in ../shared).
Pure Python (no numpy); the safetensors files are read and written byte-exact.
"""
import hashlib
import json
import shutil
import struct
import sys
from pathlib import Path

COPIED = [
    "images/image1.png",
    "images/image2.png",
    "xfeat/dense_image1_ort.safetensors",
    "xfeat/dense_image2_ort.safetensors",
    "xfeat/sparse.safetensors",
    "lighterglue/outputs.safetensors",
]
SOURCE = {"images/image1.png": "superpoint/image1.png", "images/image2.png": "superpoint/image2.png"}
LOG_ASSIGNMENT_ROWS = 128


def read_safetensors(path):
    raw = Path(path).read_bytes()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8:8 + n])
    meta = header.pop("__metadata__", {})
    tensors = {}
    for name, info in header.items():
        begin, end = info["data_offsets"]
        tensors[name] = (info["dtype"], info["shape"], raw[8 + n + begin:8 + n + end])
    return tensors, meta


def write_safetensors(path, tensors, metadata):
    """tensors: list of (name, dtype, shape, bytes), written in this order."""
    header, offset = {}, 0
    for name, dtype, shape, data in tensors:
        header[name] = {"dtype": dtype, "shape": list(shape), "data_offsets": [offset, offset + len(data)]}
        offset += len(data)
    header["__metadata__"] = metadata
    blob = json.dumps(header, separators=(",", ":")).encode("utf-8")
    blob += b" " * ((8 - len(blob) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(blob)))
        f.write(blob)
        for _, _, _, data in tensors:
            f.write(data)


def trim_intermediates(src, dst):
    tensors, meta = read_safetensors(src)
    kept = [(name, *tensors[name]) for name in
            ("desc0_after_layer0", "desc1_after_layer0", "desc0_after_layer2", "desc1_after_layer2")]
    dtype, shape, data = tensors["log_assignment_rows0to255_torch"]
    assert dtype == "F32" and shape == [1, 256, 1024], shape
    rows = data[:LOG_ASSIGNMENT_ROWS * shape[2] * 4]
    kept.append((f"log_assignment_rows0to{LOG_ASSIGNMENT_ROWS - 1}_torch", "F32",
                 [1, LOG_ASSIGNMENT_ROWS, shape[2]], rows))
    digest = hashlib.sha256(Path(src).read_bytes()).hexdigest()
    write_safetensors(dst, kept, {
        "source": f"../shared/testdata/lighterglue/intermediates.safetensors (sha256 {digest}), trimmed by "
                  "scripts/make_testdata.py: desc*_after_layer{0,2} unchanged, log-assignment rows 0-127 (PyTorch)",
        "original_source": meta.get("source", ""),
    })


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: make_testdata.py SHARED_TESTDATA_DIR OUTPUT_DIR")
    src, dst = Path(sys.argv[1]), Path(sys.argv[2])
    for rel in COPIED:
        (dst / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src / SOURCE.get(rel, rel), dst / rel)
    trim_intermediates(src / "lighterglue/intermediates.safetensors", dst / "lighterglue/intermediates.safetensors")
    lines = [f"{hashlib.sha256((dst / rel).read_bytes()).hexdigest()}  {rel}\n"
             for rel in sorted(COPIED + ["lighterglue/intermediates.safetensors"])]
    (dst / "SHA256SUMS").write_text("".join(lines))
    print("".join(lines), end="")


if __name__ == "__main__":
    main()
