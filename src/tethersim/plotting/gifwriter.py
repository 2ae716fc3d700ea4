"""An animated GIF written frame by frame (matplotlib's PillowWriter keeps them all).

A matplotlib MovieWriter: ``with writer.saving(fig, path, dpi): writer.grab_frame()``.
Each frame is rendered, quantised to 256 colours (its own local colour table) and
written to the file at once, so memory does not grow with the number of frames.
The encoding is Pillow's (PIL.GifImagePlugin.getheader / getdata).
"""
from __future__ import annotations

import io

from matplotlib.animation import AbstractMovieWriter


class StreamingGifWriter(AbstractMovieWriter):
    """GIF through Pillow, one frame at a time, looping forever."""

    def __init__(self, fps=10, metadata=None, codec=None, bitrate=None):
        super().__init__(fps=fps, metadata=metadata, codec=codec, bitrate=bitrate)
        self._file = None
        self.frames = 0

    def setup(self, fig, outfile, dpi=None):
        super().setup(fig, outfile, dpi=dpi)
        self._file = open(outfile, "wb")
        self.frames = 0

    def _render(self, **savefig_kwargs):
        from PIL import Image
        buf = io.BytesIO()
        self.fig.savefig(buf, **{**savefig_kwargs, "format": "rgba", "dpi": self.dpi})
        rgba = Image.frombuffer("RGBA", self.frame_size, buf.getbuffer(), "raw", "RGBA", 0, 1)
        background = Image.new("RGB", rgba.size, (255, 255, 255))
        background.paste(rgba, mask=rgba.getchannel("A"))
        return background.quantize(colors=256, method=Image.Quantize.FASTOCTREE)

    def grab_frame(self, **savefig_kwargs):
        from PIL import GifImagePlugin
        frame = self._render(**savefig_kwargs)
        duration = int(round(1000.0 / self.fps))
        if self.frames == 0:
            header, _ = GifImagePlugin.getheader(frame, info={"loop": 0, "duration": duration})
            for chunk in header:
                self._file.write(chunk)
        for chunk in GifImagePlugin.getdata(frame, duration=duration, include_color_table=True):
            self._file.write(chunk)
        self.frames += 1

    def finish(self):
        if self._file is not None:
            self._file.write(b";")  # GIF trailer
            self._file.close()
            self._file = None
