"""Write rendered frames to MP4 (imageio-ffmpeg) or, failing an encoder, to GIF."""

from __future__ import annotations

from pathlib import Path

import imageio.v3 as iio
import numpy as np


def write_video(frames: list[np.ndarray], path: str | Path, fps: int = 30) -> Path:
    """Encode ``frames`` (H, W, 3 uint8). A ``.gif`` path, or an MP4 when no ffmpeg encoder
    is available, gives a GIF; the path actually written is returned."""
    if not frames:
        raise ValueError("write_video: no frames to write")
    path = Path(path)
    if path.suffix.lower() != ".gif":
        try:
            iio.imwrite(path, np.stack(frames), fps=fps, codec="libx264", macro_block_size=1)
            return path
        except (ImportError, OSError, RuntimeError) as exc:
            print(f"no MP4 encoder ({exc.__class__.__name__}: {exc}); writing a GIF instead")
            path = path.with_suffix(".gif")
    iio.imwrite(path, np.stack(frames), duration=1000 / fps, loop=0)
    return path
