#!/usr/bin/python3
# The peer figure of docs/clip.md and docs/stylize.md: the reference CLIP's
# part of one iteration (15 images at 224 px, forward + backward to the
# input, fp32 and bf16 autocast). A ViT-B/32 image tower written from the
# published CLIP architecture (patch conv, class token, positional
# embedding, pre-LN, 12 pre-norm residual blocks of multi-head attention and
# a QuickGELU MLP, CLIP's fp32 LayerNorm, post-LN, projection) with random
# weights, on Debian's python3-torch (the libtorch the engine links).
# Not part of the build or the tests:
#   apt-get install python3-torch && /usr/bin/python3 scripts/peer/peer_clip.py [THREADS]
import sys, time, torch
from torch import nn

class LayerNorm(nn.LayerNorm):  # CLIP's: computed in fp32, returned in the input's dtype
    def forward(self, x): return super().forward(x.float()).to(x.dtype)

class QuickGELU(nn.Module):
    def forward(self, x): return x * torch.sigmoid(1.702 * x)

class Block(nn.Module):
    def __init__(self, d, h):
        super().__init__()
        self.attn = nn.MultiheadAttention(d, h)
        self.ln_1 = LayerNorm(d)
        self.mlp = nn.Sequential(nn.Linear(d, 4 * d), QuickGELU(), nn.Linear(4 * d, d))
        self.ln_2 = LayerNorm(d)
    def forward(self, x):
        y = self.ln_1(x)
        x = x + self.attn(y, y, y, need_weights=False)[0]
        return x + self.mlp(self.ln_2(x))

class Tower(nn.Module):
    def __init__(self, res=224, patch=32, d=768, layers=12, heads=12, out=512):
        super().__init__()
        self.conv1 = nn.Conv2d(3, d, patch, patch, bias=False)
        s = d ** -0.5
        self.cls = nn.Parameter(s * torch.randn(d))
        self.pos = nn.Parameter(s * torch.randn((res // patch) ** 2 + 1, d))
        self.ln_pre = LayerNorm(d)
        self.blocks = nn.Sequential(*[Block(d, heads) for _ in range(layers)])
        self.ln_post = LayerNorm(d)
        self.proj = nn.Parameter(s * torch.randn(d, out))
    def forward(self, x):
        x = self.conv1(x).flatten(2).permute(0, 2, 1)
        x = torch.cat([self.cls.expand(x.shape[0], 1, -1).to(x.dtype), x], 1) + self.pos.to(x.dtype)
        x = self.ln_pre(x).permute(1, 0, 2)
        x = self.blocks(x).permute(1, 0, 2)
        return self.ln_post(x[:, 0, :]) @ self.proj

torch.set_num_threads(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
torch.manual_seed(0)
model = Tower().eval()
for p in model.parameters(): p.requires_grad_(False)
images = torch.randn(15, 3, 224, 224)
for name, bf16 in (("fp32", False), ("bf16", True)):
    times = []
    for it in range(5):
        x = images.clone().requires_grad_(True)
        t = time.perf_counter()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            e = model(x)
        e.float().sum().backward()
        times.append(time.perf_counter() - t)
    print(f"peer {name}: best {1e3 * min(times[1:]):.0f} ms, mean {1e3 * sum(times[1:]) / 4:.0f} ms (first {1e3 * times[0]:.0f})")
