#!/usr/bin/env python3
"""Export MagicLeap's SuperPoint v1 checkpoint (superpoint_v1.pth) to the ONNX file hylivo reads.

  python3 scripts/export_superpoint_onnx.py superpoint_v1.pth superpoint_v1.onnx

The network is MagicLeap's SuperPointNet (magicleap/SuperPointPretrainedNetwork,
the same layers and parameter names as models/superpoint.py of
magicleap/SuperGluePretrainedNetwork): a shared VGG-style encoder (conv1a..conv4b,
three 2x2 max-pools), the detector head (convPa, convPb: 65 logits per 8x8 cell)
and the descriptor head (convDa, convDb: 256-d, L2-normalised per cell). Written
here from that description; no MagicLeap code is included.

ONNX interface (what src/features/superpoint.cpp expects): input `image`
[1, 1, H, W] (gray / 255, H and W multiples of 8), outputs `semi` [1, 65, H/8, W/8]
(logits) and `desc` [1, 256, H/8, W/8]; opset 11; H and W dynamic.
Needs only torch (Debian python3-torch); `hylivo models fetch superpoint` runs it.
Not run on the development machines (they have no torch); hylivo loads the written file
and runs it once on a blank image before installing it.
"""
import argparse
import sys


def build_network(torch):
    nn = torch.nn

    class SuperPointNet(nn.Module):
        def __init__(self):
            super().__init__()
            c1, c2, c3, c4, c5, d1 = 64, 64, 128, 128, 256, 256
            self.relu = nn.ReLU(inplace=True)
            self.pool = nn.MaxPool2d(kernel_size=2, stride=2)
            self.conv1a = nn.Conv2d(1, c1, kernel_size=3, stride=1, padding=1)
            self.conv1b = nn.Conv2d(c1, c1, kernel_size=3, stride=1, padding=1)
            self.conv2a = nn.Conv2d(c1, c2, kernel_size=3, stride=1, padding=1)
            self.conv2b = nn.Conv2d(c2, c2, kernel_size=3, stride=1, padding=1)
            self.conv3a = nn.Conv2d(c2, c3, kernel_size=3, stride=1, padding=1)
            self.conv3b = nn.Conv2d(c3, c3, kernel_size=3, stride=1, padding=1)
            self.conv4a = nn.Conv2d(c3, c4, kernel_size=3, stride=1, padding=1)
            self.conv4b = nn.Conv2d(c4, c4, kernel_size=3, stride=1, padding=1)
            self.convPa = nn.Conv2d(c4, c5, kernel_size=3, stride=1, padding=1)
            self.convPb = nn.Conv2d(c5, 65, kernel_size=1, stride=1, padding=0)
            self.convDa = nn.Conv2d(c4, c5, kernel_size=3, stride=1, padding=1)
            self.convDb = nn.Conv2d(c5, d1, kernel_size=1, stride=1, padding=0)

        def forward(self, image):
            x = self.relu(self.conv1a(image))
            x = self.pool(self.relu(self.conv1b(x)))
            x = self.relu(self.conv2a(x))
            x = self.pool(self.relu(self.conv2b(x)))
            x = self.relu(self.conv3a(x))
            x = self.pool(self.relu(self.conv3b(x)))
            x = self.relu(self.conv4a(x))
            x = self.relu(self.conv4b(x))
            semi = self.convPb(self.relu(self.convPa(x)))
            desc = self.convDb(self.relu(self.convDa(x)))
            desc = desc / torch.norm(desc, p=2, dim=1, keepdim=True)
            return semi, desc

    return SuperPointNet()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("checkpoint", help="superpoint_v1.pth (a state dict with conv1a.weight, ...)")
    parser.add_argument("output", help=".onnx file to write")
    args = parser.parse_args()
    import torch

    state = torch.load(args.checkpoint, map_location="cpu")
    for key in ("model", "state_dict"):
        if isinstance(state, dict) and key in state and isinstance(state[key], dict):
            state = state[key]
    state = {k[len("module."):] if k.startswith("module.") else k: v for k, v in state.items()}
    net = build_network(torch)
    missing, unexpected = net.load_state_dict(state, strict=False)
    if missing or unexpected:
        sys.exit(f"{args.checkpoint} is not a SuperPoint v1 state dict: missing {sorted(missing)[:4]}, "
                 f"unexpected {sorted(unexpected)[:4]}")
    net.eval()
    image = torch.rand(1, 1, 480, 640)
    with torch.no_grad():
        torch.onnx.export(net, image, args.output, opset_version=11, input_names=["image"],
                          output_names=["semi", "desc"],
                          dynamic_axes={"image": {2: "H", 3: "W"}, "semi": {2: "Hc", 3: "Wc"},
                                        "desc": {2: "Hc", 3: "Wc"}})
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
