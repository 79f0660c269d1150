// Writing rendered frames: a PNG (one image), an animated GIF or an MP4,
// encoded by Debian's ffmpeg. ffmpeg is started with posix_spawn (no fork in
// a process that holds LibTorch and GL threads) and fed raw RGB on a pipe;
// it writes a temporary file next to the target, which is renamed over it
// only when ffmpeg succeeds, so a failure never leaves a half-written file.
#pragma once

#include <string>
#include <vector>

namespace symx {

enum class OutputKind { kPng, kGif, kMp4 };

// By extension (.png, .gif, .mp4, any case); throws RenderError otherwise.
OutputKind OutputKindOf(const std::string& path);

// /usr/bin/ffmpeg, else ffmpeg on PATH; "" if there is none.
std::string FfmpegPath();

// An RGB image, top row first.
struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // width * height * 3
};

// Encodes frames (all of one size) into `path`; a PNG takes exactly one.
// Throws RenderError naming the file, with ffmpeg's last line of error.
void EncodeFrames(const std::vector<Image>& frames, OutputKind kind, int fps, const std::string& path);

}  // namespace symx
