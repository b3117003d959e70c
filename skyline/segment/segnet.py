"""A SegNet-style encoder-decoder for sky segmentation (thesis 6.1.3).

After Badrinarayanan et al.: a VGG-style encoder (conv 3x3 + batch normalization + ReLU,
each module followed by 2x2 max pooling that **records its indices**) and a mirror
decoder with as many convolutional layers, in which every module first upsamples its
input with the max-pooling indices of the corresponding encoder module
(``max_unpool2d``, no learned upsampling), then applies learnable convolutions; a final
1x1 classifier gives the class scores (softmax in the loss). Scaled down (channels,
four modules instead of five) so that it trains from scratch on two CPU cores in
minutes: no pretrained SegNet weights can be downloaded here.

As the published SegNet, the network works at one fixed input resolution (thesis 6.2.4:
480x360); images are resized to ``input_size`` for training and the output resized back
to each image's size (see :func:`skyline.segment.training.predict_sky`). Class 1 is sky.
"""

import torch
import torch.nn.functional as F
from torch import nn

__all__ = ["SegNet"]


def _convs(cin, cout, n):
    layers = []
    for k in range(n):
        layers += [
            nn.Conv2d(cin if k == 0 else cout, cout, 3, padding=1, bias=False),
            nn.BatchNorm2d(cout),
            nn.ReLU(inplace=True),
        ]
    return nn.Sequential(*layers)


class SegNet(nn.Module):
    """SegNet-style network; ``forward`` takes RGB in [0, 1], ``(B, 3, H, W)``.

    Parameters
    ----------
    widths : channels of the encoder modules (decoder mirrors them).
    convs : convolutions per module (VGG16 / SegNet: 2, 2, 3, 3, 3).
    n_classes : output classes (2: non-sky, sky).
    input_size : the fixed ``(height, width)`` the network is used at.
    """

    def __init__(
        self, widths=(16, 32, 64, 64), convs=(2, 2, 3, 3), n_classes=2, input_size=(120, 160)
    ):
        super().__init__()
        if len(widths) != len(convs):
            raise ValueError("widths and convs must have the same length")
        self.config = dict(
            widths=list(widths),
            convs=list(convs),
            n_classes=int(n_classes),
            input_size=[int(input_size[0]), int(input_size[1])],
        )
        self.encoders = nn.ModuleList()
        cin = 3
        for w, n in zip(widths, convs):
            self.encoders.append(_convs(cin, w, n))
            cin = w
        self.decoders = nn.ModuleList()
        rev = list(zip(widths, convs))[::-1]
        for k, (w, n) in enumerate(rev):
            cout = rev[k + 1][0] if k + 1 < len(rev) else widths[0]
            # n convolutions per decoder module: n-1 at width w, the last one to cout
            layers = []
            for i in range(n):
                last = i == n - 1
                layers += [
                    nn.Conv2d(w, cout if last else w, 3, padding=1, bias=False),
                    nn.BatchNorm2d(cout if last else w),
                    nn.ReLU(inplace=True),
                ]
            self.decoders.append(nn.Sequential(*layers))
        self.classifier = nn.Conv2d(widths[0], n_classes, 1)
        self.register_buffer("mean", torch.full((1, 3, 1, 1), 0.5))
        self.register_buffer("std", torch.full((1, 3, 1, 1), 0.25))

    def forward(self, x):
        """Class logits of a batch of images (6.1.3: max-unpooling with the encoder's indices).

        Parameters
        ----------
        x : torch.Tensor (n, 3, h, w)
            RGB in [0, 1].

        Returns
        -------
        torch.Tensor (n, n_classes, h, w)
        """
        x = (x - self.mean) / self.std
        indices, sizes = [], []
        for enc in self.encoders:
            x = enc(x)
            sizes.append(x.shape[-2:])
            x, idx = F.max_pool2d(x, 2, 2, return_indices=True)
            indices.append(idx)
        for dec, idx, size in zip(self.decoders, indices[::-1], sizes[::-1]):
            x = F.max_unpool2d(x, idx, 2, 2, output_size=size)
            x = dec(x)
        return self.classifier(x)
