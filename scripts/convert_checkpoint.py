#!/usr/bin/env python3
"""Convert an official PyTorch checkpoint (.pth / .pt) to .safetensors for hylivo.

hylivo's transformer matchers (src/glue) read weights by the official
parameter names of cvg/LightGlue and magicleap/SuperGluePretrainedNetwork.
This script loads a checkpoint with torch, normalises the names and writes the
safetensors format by hand (8-byte little-endian header length, JSON header,
raw little-endian data), so only `torch` is needed (no `safetensors` package).

  python3 scripts/convert_checkpoint.py superpoint_lightglue.pth \
      ../shared/models/lightglue/superpoint_lightglue.safetensors
  python3 scripts/convert_checkpoint.py superglue_outdoor.pth \
      ../shared/models/superglue/superglue_outdoor.safetensors

Renames applied (as the official LightGlue loader does): `self_attn.<i>.` ->
`transformers.<i>.self_attn.`, `cross_attn.<i>.` -> `transformers.<i>.cross_attn.`;
a leading `module.` (DataParallel) and, with --strip-prefix P, a leading P are
removed; a checkpoint that wraps its state dict under "model" or "state_dict"
is unwrapped. Floating tensors are written as F32, integer tensors as I64.

Written without access to torch on the development machines: the safetensors
writer is exercised by `--selftest`, the torch loading path is untested here.
"""
import argparse
import json
import re
import struct
import sys

DTYPE_SIZE = {"F32": 4, "I64": 8, "I32": 4}


def write_safetensors(path, tensors, metadata=None):
    """tensors: dict name -> (dtype, shape, raw little-endian bytes), dtype in DTYPE_SIZE."""
    header = {}
    offset = 0
    names = sorted(tensors)
    for name in names:
        dtype, shape, data = tensors[name]
        count = 1
        for d in shape:
            count *= d
        if len(data) != count * DTYPE_SIZE[dtype]:
            raise ValueError(f"{name}: {len(data)} bytes for shape {shape} of {dtype}")
        header[name] = {"dtype": dtype, "shape": list(shape), "data_offsets": [offset, offset + len(data)]}
        offset += len(data)
    if metadata:
        header["__metadata__"] = {str(k): str(v) for k, v in metadata.items()}
    blob = json.dumps(header, separators=(",", ":")).encode("utf-8")
    blob += b" " * ((8 - len(blob) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(blob)))
        f.write(blob)
        for name in names:
            f.write(tensors[name][2])


def official_name(name, strip_prefix):
    if name.startswith("module."):
        name = name[len("module."):]
    if strip_prefix and name.startswith(strip_prefix):
        name = name[len(strip_prefix):]
    name = re.sub(r"^self_attn\.(\d+)\.", r"transformers.\1.self_attn.", name)
    name = re.sub(r"^cross_attn\.(\d+)\.", r"transformers.\1.cross_attn.", name)
    return name


def convert(src, dst, strip_prefix):
    import torch  # only needed for real checkpoints

    state = torch.load(src, map_location="cpu")
    for key in ("model", "state_dict"):
        if isinstance(state, dict) and key in state and isinstance(state[key], dict):
            state = state[key]
    tensors = {}
    for name, value in state.items():
        if not torch.is_tensor(value):
            continue
        t = value.detach().contiguous()
        if t.is_floating_point():
            dtype, t = "F32", t.to(torch.float32)
        else:
            dtype, t = "I64", t.to(torch.int64)
        data = t.numpy().astype(t.numpy().dtype.newbyteorder("<")).tobytes()
        tensors[official_name(name, strip_prefix)] = (dtype, tuple(t.shape), data)
    write_safetensors(dst, tensors, {"source": src})
    print(f"wrote {len(tensors)} tensors to {dst}")


def selftest(dst):
    """Writes a small file with known values (read back by hylivo's glue tests)."""
    import array

    values = array.array("f", [0.5 * i for i in range(6)])
    ints = array.array("q", [-1, 7])
    if sys.byteorder != "little":
        values.byteswap()
        ints.byteswap()
    write_safetensors(dst, {
        official_name("self_attn.0.Wqkv.weight", ""): ("F32", (2, 3), values.tobytes()),
        official_name("module.net.bin_score", "net."): ("F32", (), array.array("f", [1.25]).tobytes()),
        "counts": ("I64", (2,), ints.tobytes()),
    }, {"source": "selftest"})


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("checkpoint", nargs="?", help="official .pth/.pt file")
    parser.add_argument("output", help=".safetensors file to write")
    parser.add_argument("--strip-prefix", default="", help="remove this leading name prefix (e.g. 'net.')")
    parser.add_argument("--selftest", action="store_true", help="write a small known file instead")
    args = parser.parse_args()
    if args.selftest:
        selftest(args.output)
    elif args.checkpoint:
        convert(args.checkpoint, args.output, args.strip_prefix)
    else:
        parser.error("a checkpoint is required (or --selftest)")


if __name__ == "__main__":
    main()
