"""Tiny randomly initialised models, saved the way a user's weights are laid out.

Each builder writes a ``save_pretrained`` folder (model + tokenizer/processor config) or an
``.onnx`` file under ``root`` and returns its path; the adapters then load it through the
same code path as real weights. Image sizes are small so a forward pass takes milliseconds.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

WORDS = (
    "chair", "sofa", "tv", "bed", "plant", "toilet", "table", "chest", "of", "drawers",
    "monitor", "seems", "like", "there", "is", "a", "ahead", "lamp", "cushion", "couch",
    "potted", "picture", "photo", "seat", "exercise", "machine",
)  # fmt: skip


def _bert_vocab(path: Path) -> Path:
    tokens = ["[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", ".", *WORDS]
    path.write_text("\n".join(tokens) + "\n", encoding="utf-8")
    return path


def grounding_dino(
    root: Path,
    seed: int = 0,
    shortest_edge: int = 96,
    longest_edge: int = 160,
    num_queries: int = 30,
) -> Path:
    import torch
    from transformers import (
        BertTokenizer,
        GroundingDinoConfig,
        GroundingDinoForObjectDetection,
        GroundingDinoImageProcessorPil,
        GroundingDinoProcessor,
    )

    out = root / "grounding-dino-tiny"
    out.mkdir(parents=True, exist_ok=True)
    tok = BertTokenizer(vocab=str(_bert_vocab(root / "gdino-vocab.txt")))
    cfg = GroundingDinoConfig(
        d_model=32,
        encoder_layers=1,
        decoder_layers=2,  # the decoder needs >= 2 layers
        encoder_ffn_dim=32,
        decoder_ffn_dim=32,
        encoder_attention_heads=2,
        decoder_attention_heads=2,
        num_queries=num_queries,
        num_feature_levels=2,
        encoder_n_points=2,
        decoder_n_points=2,
        backbone_config={
            "model_type": "swin",
            "embed_dim": 8,
            "depths": [1, 1],
            "num_heads": [1, 1],
            "window_size": 7,
            "image_size": 224,
            "out_indices": [1, 2],
        },
        text_config={
            "model_type": "bert",
            "vocab_size": len(WORDS) + 6,
            "hidden_size": 32,
            "num_hidden_layers": 1,
            "num_attention_heads": 2,
            "intermediate_size": 32,
        },
    )
    torch.manual_seed(seed)
    GroundingDinoForObjectDetection(cfg).eval().save_pretrained(out)
    image = GroundingDinoImageProcessorPil(
        size={"shortest_edge": shortest_edge, "longest_edge": longest_edge}
    )
    GroundingDinoProcessor(image_processor=image, tokenizer=tok).save_pretrained(out)
    return out


def _clip_tokenizer(root: Path):  # type: ignore[no-untyped-def]
    from transformers import CLIPTokenizer

    letters = "abcdefghijklmnopqrstuvwxyz"
    # OWL treats a query whose first token id is 0 as padding: keep the specials off id 0.
    tokens = ["!", *letters, *(c + "</w>" for c in letters), "<|startoftext|>", "<|endoftext|>"]
    vocab = {t: i for i, t in enumerate(tokens)}
    (root / "clip-vocab.json").write_text(json.dumps(vocab), encoding="utf-8")
    (root / "clip-merges.txt").write_text("#version: 0.2\n", encoding="utf-8")
    return CLIPTokenizer(str(root / "clip-vocab.json"), str(root / "clip-merges.txt")), vocab


def owlv2(root: Path, seed: int = 0, image_size: int = 64) -> Path:
    import torch
    from transformers import (
        Owlv2Config,
        Owlv2ForObjectDetection,
        Owlv2ImageProcessorPil,
        Owlv2Processor,
    )

    out = root / "owlv2-tiny"
    out.mkdir(parents=True, exist_ok=True)
    tok, vocab = _clip_tokenizer(root)
    text = {
        "vocab_size": len(vocab),
        "hidden_size": 32,
        "intermediate_size": 37,
        "num_hidden_layers": 1,
        "num_attention_heads": 2,
        "max_position_embeddings": 16,
        "bos_token_id": vocab["<|startoftext|>"],
        "eos_token_id": vocab["<|endoftext|>"],
        "pad_token_id": vocab["<|endoftext|>"],
    }
    vision = {
        "hidden_size": 32,
        "intermediate_size": 37,
        "num_hidden_layers": 1,
        "num_attention_heads": 2,
        "image_size": image_size,
        "patch_size": 16,
    }
    # projection_dim must equal the text hidden size for the detection head.
    cfg = Owlv2Config(text_config=text, vision_config=vision, projection_dim=32)
    torch.manual_seed(seed)
    Owlv2ForObjectDetection(cfg).eval().save_pretrained(out)
    image = Owlv2ImageProcessorPil(size={"height": image_size, "width": image_size})
    Owlv2Processor(image_processor=image, tokenizer=tok).save_pretrained(out)
    return out


def blip2_itm(root: Path, seed: int = 0, image_size: int = 32) -> Path:
    import torch
    from transformers import (
        BertTokenizer,
        Blip2Config,
        Blip2ForImageTextRetrieval,
        Blip2Processor,
        BlipImageProcessorPil,
    )

    out = root / "blip2-itm-tiny"
    out.mkdir(parents=True, exist_ok=True)
    tok = BertTokenizer(vocab=str(_bert_vocab(root / "blip-vocab.txt")))
    cfg = Blip2Config(
        vision_config={
            "hidden_size": 32,
            "intermediate_size": 37,
            "num_hidden_layers": 1,
            "num_attention_heads": 2,
            "image_size": image_size,
            "patch_size": 8,
        },
        qformer_config={
            "vocab_size": len(WORDS) + 6,
            "hidden_size": 32,
            "num_hidden_layers": 1,
            "num_attention_heads": 2,
            "intermediate_size": 37,
            "encoder_hidden_size": 32,
            "use_qformer_text_input": True,
        },
        num_query_tokens=4,
        image_text_hidden_size=16,
    )
    torch.manual_seed(seed)
    Blip2ForImageTextRetrieval(cfg).eval().save_pretrained(out)
    image = BlipImageProcessorPil(size={"height": image_size, "width": image_size})
    Blip2Processor(image_processor=image, tokenizer=tok, num_query_tokens=None).save_pretrained(out)
    return out


def sam(root: Path, seed: int = 0) -> Path:
    import torch
    from transformers import SamConfig, SamImageProcessorPil, SamModel, SamProcessor

    out = root / "sam-tiny"
    out.mkdir(parents=True, exist_ok=True)
    cfg = SamConfig(
        vision_config={
            "hidden_size": 32,
            "intermediate_size": 37,
            "num_hidden_layers": 2,
            "num_attention_heads": 2,
            "image_size": 1024,
            "patch_size": 16,
            "output_channels": 16,
            "global_attn_indexes": [1],
            "window_size": 8,
            "num_pos_feats": 8,
            "mlp_dim": 37,
        },
        prompt_encoder_config={
            "hidden_size": 16,
            "image_size": 1024,
            "patch_size": 16,
            "mask_input_channels": 4,
            "image_embedding_size": 64,
        },
        mask_decoder_config={
            "hidden_size": 16,
            "mlp_dim": 32,
            "num_hidden_layers": 2,
            "num_attention_heads": 2,
            "iou_head_hidden_dim": 16,
            "attention_downsample_rate": 2,
            "num_multimask_outputs": 3,
        },
    )
    torch.manual_seed(seed)
    SamModel(cfg).eval().save_pretrained(out)
    SamProcessor(image_processor=SamImageProcessorPil()).save_pretrained(out)
    return out


def yolo_constant_onnx(
    path: Path, predictions: np.ndarray, size: tuple[int, int] = (640, 640)
) -> Path:
    """An ONNX graph ``images (1, 3, H, W) -> output0`` that returns ``predictions``
    (shape ``(1, 4 + C, N)``) plus ``0 * mean(images)``, so the input is really consumed."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    h, w = size
    pred = predictions.astype(np.float32)
    nodes = [
        helper.make_node("Constant", [], ["pred"], value=numpy_helper.from_array(pred, "pred")),
        helper.make_node("ReduceMean", ["images"], ["mean"], keepdims=0),
        helper.make_node("Constant", [], ["zero"], value=numpy_helper.from_array(
            np.array(0.0, np.float32), "zero")),
        helper.make_node("Mul", ["mean", "zero"], ["nothing"]),
        helper.make_node("Add", ["pred", "nothing"], ["output0"]),
    ]  # fmt: skip
    graph = helper.make_graph(
        nodes,
        "yolo-constant",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, h, w])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, list(pred.shape))],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return path


def yolo_conv_onnx(path: Path, num_classes: int = 80, seed: int = 0, size: int = 64) -> Path:
    """A tiny random convolutional YOLOv8-shaped head: ``(1, 3, S, S) -> (1, 4 + C, N)``
    with sigmoid class scores and boxes in network pixels (N = (S / 8)^2)."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    rng = np.random.default_rng(seed)
    ch = 4 + num_classes
    n = (size // 8) ** 2
    wconv = rng.normal(0, 0.5, (ch, 3, 8, 8)).astype(np.float32)
    inits = [
        numpy_helper.from_array(wconv, "w"),
        numpy_helper.from_array(np.array([1, ch, n], np.int64), "shape"),
        numpy_helper.from_array(np.array([size], np.float32), "scale"),
    ]
    nodes = [
        helper.make_node("Conv", ["images", "w"], ["feat"], strides=[8, 8]),
        helper.make_node("Reshape", ["feat", "shape"], ["flat"]),
        helper.make_node("Sigmoid", ["flat"], ["sig"]),
        helper.make_node("Split", ["sig"], ["box01", "cls"], axis=1, num_outputs=2),
        helper.make_node("Mul", ["box01", "scale"], ["box"]),
        helper.make_node("Concat", ["box", "cls"], ["output0"], axis=1),
    ]
    # Split sizes: opset 18 takes them from num_outputs only when equal; give them explicitly.
    nodes[3] = helper.make_node("Split", ["sig", "split"], ["box01", "cls"], axis=1)
    inits.append(numpy_helper.from_array(np.array([4, num_classes], np.int64), "split"))
    graph = helper.make_graph(
        nodes,
        "yolo-conv",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, size, size])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, ch, n])],
        initializer=inits,
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return path
