"""The sky context network on OpenCV's DNN module: its graph written as ONNX from the
network's arrays, without torch or the ``onnx`` package.

OpenCV's DNN module runs the network's convolutions with fused bias and ReLU kernels on
every core: 15 ms for a 288 x 384 photo against 24 ms in torch and 31 ms in plain numpy
(:func:`skyline.context.forward.reference_forward`, which stays the readable definition
and the tests' reference). It reads networks as ONNX; :func:`onnx_bytes` writes the graph
of a :class:`~skyline.context.forward.ContextNet` (its batch norms folded into the
convolutions) in ONNX's protocol-buffer encoding with a few lines of varints, so that any
network file of :mod:`skyline.context.network` runs this way, the shipped one and one
trained by a user alike.

The graph (opset 17)::

    x (n, 3, h, w) -> [Conv 3x3 (stride, dilation, pad) -> Relu] x 11  (the encoder)
    e4 + Relu(Conv1x1(GlobalAveragePool(e4)))                          (image context)
    4 x [Resize x2 (linear, pytorch_half_pixel) -> Concat(skip) -> Conv 3x3 -> Relu]
    Conv 1x1 -> Resize x2 -> logits (n, 1, h, w)

``h`` and ``w`` are multiples of 32, so every upsampling is by exactly 2 (the sizes torch's
``interpolate(size=...)`` gives).
"""

from __future__ import annotations

import struct

import numpy as np

__all__ = ["onnx_bytes", "dnn_net"]

_OPSET = 17
_IR_VERSION = 8
_FLOAT, _INT64 = 1, 7  # TensorProto.DataType
_ATTR_FLOAT, _ATTR_INT, _ATTR_STRING, _ATTR_INTS = 1, 2, 3, 7  # AttributeProto.AttributeType


# --------------------------------------------------------------------------- protobuf
def _varint(n):
    n = int(n)
    if n < 0:
        n += 1 << 64  # int64 fields: two's complement in ten bytes
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def _key(field, wire):
    return _varint((field << 3) | wire)


def _int(field, value):
    return _key(field, 0) + _varint(value)


def _bytes(field, data):
    data = data.encode() if isinstance(data, str) else bytes(data)
    return _key(field, 2) + _varint(len(data)) + data


def _float(field, value):
    return _key(field, 5) + struct.pack("<f", float(value))


# --------------------------------------------------------------------------- ONNX messages
def _tensor(name, array):
    """TensorProto: dims (1), data_type (2), name (8), raw_data (9, little-endian)."""
    a = np.ascontiguousarray(array)
    kind = {np.dtype(np.float32): _FLOAT, np.dtype(np.int64): _INT64}[a.dtype]
    dims = b"".join(_int(1, d) for d in a.shape)
    return dims + _int(2, kind) + _bytes(8, name) + _bytes(9, a.astype(a.dtype.newbyteorder("<")))


def _attribute(name, value):
    """AttributeProto: name (1), f (2), i (3), s (4), ints (8), type (20)."""
    if isinstance(value, float):
        body = _float(2, value) + _int(20, _ATTR_FLOAT)
    elif isinstance(value, int):
        body = _int(3, value) + _int(20, _ATTR_INT)
    elif isinstance(value, str):
        body = _bytes(4, value) + _int(20, _ATTR_STRING)
    else:
        body = b"".join(_int(8, v) for v in value) + _int(20, _ATTR_INTS)
    return _bytes(1, name) + body


def _node(op, inputs, outputs, **attributes):
    """NodeProto: input (1), output (2), name (3), op_type (4), attribute (5)."""
    body = b"".join(_bytes(1, i) for i in inputs) + b"".join(_bytes(2, o) for o in outputs)
    body += _bytes(3, outputs[0]) + _bytes(4, op)
    body += b"".join(_bytes(5, _attribute(k, v)) for k, v in attributes.items())
    return body


def _value_info(name, dims):
    """ValueInfoProto of a float tensor: name (1), type (2) -> tensor_type (1) -> elem_type
    (1), shape (2) -> dim (1) -> dim_value (1) / dim_param (2)."""
    shape = b"".join(_bytes(1, _bytes(2, d) if isinstance(d, str) else _int(1, d)) for d in dims)
    return _bytes(1, name) + _bytes(2, _bytes(1, _int(1, _FLOAT) + _bytes(2, shape)))


# --------------------------------------------------------------------------- the graph
def onnx_bytes(model):
    """The ONNX model (bytes) of a context network, for :func:`cv2.dnn.readNetFromONNX`.

    Parameters
    ----------
    model : skyline.context.forward.ContextNet

    Returns
    -------
    bytes
        A ModelProto: one graph, input ``x`` (n, 3, h, w) of normalized photos, output
        ``logits`` (n, 1, h, w); ``h``, ``w`` multiples of 32.
    """
    nodes, inits = [], []

    def weight(name, array):
        inits.append(_tensor(name, np.asarray(array, np.float32)))
        return name

    def conv(name, x, kernels, bias, stride=1, dilation=1):
        k = np.concatenate(kernels, axis=2) if len(kernels) > 1 else kernels[0]  # (3,3,c,o)
        w = weight(f"{name}.w", k.transpose(3, 2, 0, 1))  # ONNX: (out, in, kh, kw)
        b = weight(f"{name}.b", bias)
        pad = dilation * (k.shape[0] // 2)
        nodes.append(
            _node(
                "Conv",
                [x, w, b],
                [f"{name}.conv"],
                kernel_shape=[k.shape[0], k.shape[1]],
                strides=[stride, stride],
                dilations=[dilation, dilation],
                pads=[pad, pad, pad, pad],
            )
        )
        nodes.append(_node("Relu", [f"{name}.conv"], [name]))
        return name

    scales = weight("scales2", np.array([1.0, 1.0, 2.0, 2.0], np.float32))

    def up(name, x):
        nodes.append(
            _node(
                "Resize",
                [x, "", scales],
                [name],
                mode="linear",
                coordinate_transformation_mode="pytorch_half_pixel",
            )
        )
        return name

    # the blocks in the network's order: the encoder's (enc0.0 ... enc4.2), the decoder's
    encoder = [(k, v) for k, v in model.blocks.items() if k.startswith("enc")]
    decoder = [(k, v) for k, v in model.blocks.items() if k.startswith("dec")]
    x, skips = "x", []
    for i, (name, (kernels, bias, s, d)) in enumerate(encoder):
        if s == 2 and i > 0:
            skips.append(x)
        x = conv(name, x, kernels, bias, s, d)
    g_w, g_b = model.glob  # (c, c) transposed: out = mean @ g_w + g_b
    nodes.append(_node("GlobalAveragePool", [x], ["glob.mean"]))
    gw = weight("glob.w", g_w.T[:, :, None, None])
    gb = weight("glob.b", g_b)
    nodes.append(_node("Conv", ["glob.mean", gw, gb], ["glob.lin"], kernel_shape=[1, 1]))
    nodes.append(_node("Relu", ["glob.lin"], ["glob.relu"]))
    nodes.append(_node("Add", [x, "glob.relu"], ["glob"]))
    x = "glob"
    for (name, (kernels, bias, _, _)), skip in zip(decoder, reversed(skips)):
        nodes.append(_node("Concat", [up(f"{name}.up", x), skip], [f"{name}.cat"], axis=1))
        x = conv(name, f"{name}.cat", kernels, bias)
    head_w, head_b = model.head
    hw = weight("head.w", np.asarray(head_w, np.float32)[None, :, None, None])
    hb = weight("head.b", np.array([head_b], np.float32))
    nodes.append(_node("Conv", [x, hw, hb], ["head"], kernel_shape=[1, 1]))
    up("logits", "head")
    graph = b"".join(_bytes(1, n) for n in nodes) + _bytes(2, "sky_context_net")
    graph += b"".join(_bytes(5, t) for t in inits)
    graph += _bytes(11, _value_info("x", ["n", 3, "h", "w"]))
    graph += _bytes(12, _value_info("logits", ["n", 1, "h", "w"]))
    opset = _bytes(1, "") + _int(2, _OPSET)
    return _int(1, _IR_VERSION) + _bytes(2, "skyline") + _bytes(7, graph) + _bytes(8, opset)


def dnn_net(model):
    """An OpenCV DNN network of a context network (:func:`onnx_bytes`).

    Parameters
    ----------
    model : skyline.context.forward.ContextNet

    Returns
    -------
    cv2.dnn.Net
    """
    import cv2

    return cv2.dnn.readNetFromONNX(np.frombuffer(onnx_bytes(model), np.uint8))
