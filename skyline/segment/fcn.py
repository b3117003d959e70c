"""An FCN-8s-style fully convolutional network for sky segmentation (thesis 6.1.2).

The architecture follows Long et al.'s FCN-8s (thesis Figure 6.1) scaled down so that it
trains from scratch on two CPU cores in minutes (no pretrained VGG weights can be
downloaded here, so the thesis's transfer learning cannot be reproduced):

* a VGG-style encoder of five conv modules (2, 2, 3, 3, 3 convolutions of 3x3, padding
  1, stride 1, each followed by ReLU; batch normalization is added because the network
  is trained from scratch), each module followed by 2x2 max pooling of stride 2;
* ``conv6`` / ``conv7`` (the fully connected layers made convolutional), each followed
  by ReLU and 50% dropout, and ``score_fr``, the 1x1 compression to N classes;
* the skip architecture "from coarse to fine": the stride-32 score is upsampled x2 by a
  learnable deconvolution (initialized bilinear, eq. 6.2) and added to a 1x1 score of
  ``pool4``; that sum is upsampled x2 and added to a 1x1 score of ``pool3``; the result is
  upsampled x8 to the input resolution. ``fusion_stride=16`` (FCN-16s) stops after the
  ``pool4`` fusion and upsamples x16, ``fusion_stride=32`` (FCN-32s) upsamples the
  stride-32 score directly x32 (the variants of Table 6.1).
* the crop layer: inputs of any size are padded to a multiple of 32 and the output is
  cropped back, so the network takes images of arbitrary size (FCN's advantage over
  SegNet, thesis 6.3.7).

Class 1 is sky, class 0 non-sky.
"""

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

__all__ = ["FCN", "FCN8s", "bilinear_kernel"]


def bilinear_kernel(channels, size):
    """Weights of a ``ConvTranspose2d(channels, channels, size)`` that upsamples bilinearly
    (FCN's initialization of its upsampling layers, 6.1.2).

    Parameters
    ----------
    channels : int
    size : int
        Kernel side.

    Returns
    -------
    torch.Tensor (channels, channels, size, size)
    """
    factor = (size + 1) // 2
    center = factor - 1 if size % 2 == 1 else factor - 0.5
    og = np.ogrid[:size, :size]
    filt = (1 - abs(og[0] - center) / factor) * (1 - abs(og[1] - center) / factor)
    weight = np.zeros((channels, channels, size, size), dtype=np.float32)
    weight[range(channels), range(channels)] = filt
    return torch.from_numpy(weight)


def _module(cin, cout, n_convs, batch_norm):
    layers = []
    for k in range(n_convs):
        layers.append(nn.Conv2d(cin if k == 0 else cout, cout, 3, padding=1, bias=not batch_norm))
        if batch_norm:
            layers.append(nn.BatchNorm2d(cout))
        layers.append(nn.ReLU(inplace=True))
    return nn.Sequential(*layers)


class FCN(nn.Module):
    """FCN-8s/16s/32s-style network; ``forward`` takes RGB in [0, 1], ``(B, 3, H, W)``, any H, W.

    Parameters
    ----------
    widths : channels of the five conv modules (VGG16: 64, 128, 256, 512, 512).
    head : channels of conv6 / conv7 (VGG16: 4096).
    n_classes : output classes (2: non-sky, sky).
    dropout : dropout ratio after conv6 and conv7 (thesis: 50%).
    batch_norm : batch normalization after each conv (not in the original).
    fusion_stride : 8 (FCN-8s), 16 (FCN-16s) or 32 (FCN-32s): the finest skip fused.
    """

    STRIDE = 32
    CONVS = (2, 2, 3, 3, 3)

    def __init__(
        self,
        widths=(16, 32, 48, 64, 96),
        head=128,
        n_classes=2,
        dropout=0.5,
        batch_norm=True,
        fusion_stride=8,
    ):
        super().__init__()
        if fusion_stride not in (8, 16, 32):
            raise ValueError(f"fusion_stride must be 8, 16 or 32, got {fusion_stride!r}")
        self.fusion_stride = int(fusion_stride)
        self.config = dict(
            widths=list(widths),
            head=int(head),
            n_classes=int(n_classes),
            dropout=float(dropout),
            batch_norm=bool(batch_norm),
            fusion_stride=self.fusion_stride,
        )
        cin = 3
        self.blocks = nn.ModuleList()
        for w, n in zip(widths, self.CONVS):
            self.blocks.append(_module(cin, w, n, batch_norm))
            cin = w
        self.conv6 = nn.Sequential(
            nn.Conv2d(widths[4], head, 3, padding=1), nn.ReLU(inplace=True), nn.Dropout2d(dropout)
        )
        self.conv7 = nn.Sequential(
            nn.Conv2d(head, head, 1), nn.ReLU(inplace=True), nn.Dropout2d(dropout)
        )
        self.score_fr = nn.Conv2d(head, n_classes, 1)
        self.score_pool4 = nn.Conv2d(widths[3], n_classes, 1)
        self.score_pool3 = nn.Conv2d(widths[2], n_classes, 1)
        self.upscore2 = nn.ConvTranspose2d(n_classes, n_classes, 4, stride=2, padding=1, bias=False)
        self.upscore_pool4 = nn.ConvTranspose2d(
            n_classes, n_classes, 4, stride=2, padding=1, bias=False
        )
        # final upsampling to the input: kernel 2 x stride, padding stride / 2 (eq. 6.2)
        f = self.fusion_stride
        self.upscore_final = nn.ConvTranspose2d(
            n_classes, n_classes, 2 * f, stride=f, padding=f // 2, bias=False
        )
        for up in (self.upscore2, self.upscore_pool4, self.upscore_final):
            with torch.no_grad():
                up.weight.copy_(bilinear_kernel(n_classes, up.kernel_size[0]))
        # The skip scores start at zero, as in FCN's staged training (32s -> 16s -> 8s).
        for sc in (self.score_pool4, self.score_pool3):
            nn.init.zeros_(sc.weight)
            nn.init.zeros_(sc.bias)
        self.register_buffer("mean", torch.full((1, 3, 1, 1), 0.5))
        self.register_buffer("std", torch.full((1, 3, 1, 1), 0.25))

    def forward(self, x):
        """Class logits of a batch of images (6.1.2: the skip connections of FCN-8s / 16s / 32s).

        Parameters
        ----------
        x : torch.Tensor (n, 3, h, w)
            RGB in [0, 1]; padded to the network's stride inside, cropped back.

        Returns
        -------
        torch.Tensor (n, n_classes, h, w)
        """
        h, w = x.shape[-2:]
        ph = (-h) % self.STRIDE
        pw = (-w) % self.STRIDE
        x = (x - self.mean) / self.std
        if ph or pw:
            x = F.pad(x, (0, pw, 0, ph), mode="replicate")
        feats = []
        for block in self.blocks:
            x = F.max_pool2d(block(x), 2, 2)
            feats.append(x)
        pool3, pool4, pool5 = feats[2], feats[3], feats[4]
        s = self.score_fr(self.conv7(self.conv6(pool5)))  # stride 32
        if self.fusion_stride <= 16:
            s = self.upscore2(s) + self.score_pool4(pool4)  # stride 16
        if self.fusion_stride == 8:
            s = self.upscore_pool4(s) + self.score_pool3(pool3)  # stride 8
        s = self.upscore_final(s)  # stride 1
        return s[..., :h, :w]  # crop layer


class FCN8s(FCN):
    """:class:`FCN` with ``fusion_stride=8`` (the default), the FCN-8s of thesis 6.1.2."""
