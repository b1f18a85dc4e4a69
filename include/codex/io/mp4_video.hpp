// H.264 MP4 video files through FFmpeg's libraries (Debian: libavcodec-dev, libavformat-dev,
// libswscale-dev, libavutil-dev; the CMake target codex::video links them). Used to film evaluation
// trials; any renderer that gives RGB frames can write one.
//
//   Mp4Writer      RGB frames (top row first) -> yuv420p H.264 (libx264 when the libavcodec has
//                  it, else FFmpeg's first H.264 encoder) in an MP4, at a fixed frame rate, with
//                  optional named chapters (for a trial: approach, grasp, close, move + actuate).
//                  The file appears only when finish() succeeds (written beside it, then renamed).
//   read_mp4_info  opens a video with the same libraries, decodes every frame and reports the
//                  frame count, size, rate and chapters: how a test checks a written file.
#pragma once

#include <codex/error.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/dict.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/mem.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace codex {

struct Mp4Options {
  int fps = 30;
  // x264's constant rate factor (0 lossless .. 51; 23 is x264's default) and speed preset.
  int crf = 23;
  std::string preset = "medium";
  // Named chapters, in order; begin_chapter(k) marks where chapter k starts. Chapter 0 starts at
  // the first frame unless marked later; chapters never begun are left out of the file.
  std::vector<std::string> chapter_titles;
  int encoder_threads = 1;  // 0: the encoder's choice
  // FFmpeg's log level is process-wide: true lowers it to errors only (x264 otherwise prints a
  // dozen statistics lines per video on stderr); false leaves it as it is.
  bool quiet_ffmpeg_log = true;
};

struct Mp4Chapter {
  std::string title;
  double start_s = 0, end_s = 0;
};

struct Mp4Info {
  int width = 0, height = 0;
  long frames = 0;  // decoded frames
  double fps = 0;   // the stream's average frame rate
  double duration_s = 0;
  std::string codec;  // e.g. "h264"
  std::vector<Mp4Chapter> chapters;
};

namespace detail {
inline std::string av_error_text(int code) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buffer, sizeof(buffer));
  return buffer;
}
inline void av_check(int code, const std::string& what, const std::filesystem::path& path) {
  if (code < 0)
    throw Error("video '" + path.string() + "': " + what + " failed: " + av_error_text(code));
}
}  // namespace detail

class Mp4Writer {
 public:
  Mp4Writer(std::filesystem::path path, int width, int height, Mp4Options options = {})
      : path_(std::move(path)), tmp_(path_.string() + ".tmp"), width_(width), height_(height),
        options_(std::move(options)) {
    if (width < 2 || height < 2 || width % 2 || height % 2)
      throw Error("video '" + path_.string() + "': yuv420p needs an even width and height >= 2 (got " +
                  std::to_string(width) + " x " + std::to_string(height) + ")");
    if (options_.fps < 1 || options_.fps > 240)
      throw Error("video '" + path_.string() + "': fps must be in [1, 240] (got " +
                  std::to_string(options_.fps) + ")");
    if (options_.crf < 0 || options_.crf > 51)
      throw Error("video '" + path_.string() + "': crf must be in [0, 51] (got " +
                  std::to_string(options_.crf) + ")");
    if (options_.quiet_ffmpeg_log && av_log_get_level() > AV_LOG_ERROR)
      av_log_set_level(AV_LOG_ERROR);
    try {
      open();
    } catch (...) {
      release();
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
      throw;
    }
  }
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;
  // Without finish(), nothing is left behind.
  ~Mp4Writer() {
    release();
    if (!finished_) {
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }

  int width() const { return width_; }
  int height() const { return height_; }
  long frames() const { return frames_; }
  const std::filesystem::path& path() const { return path_; }

  // Chapter k starts with the next frame added.
  void begin_chapter(std::size_t k) {
    if (k >= options_.chapter_titles.size())
      throw Error("video '" + path_.string() + "': chapter " + std::to_string(k) + " of " +
                  std::to_string(options_.chapter_titles.size()));
    chapter_start_[k] = frames_;
  }

  // One frame: width * height * 3 bytes of RGB, top row first.
  void add_frame(const std::vector<unsigned char>& rgb) {
    if (finished_) throw Error("video '" + path_.string() + "': add_frame after finish");
    if (rgb.size() != static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3)
      throw Error("video '" + path_.string() + "': a frame of " + std::to_string(rgb.size()) +
                  " bytes is not " + std::to_string(width_) + " x " + std::to_string(height_) +
                  " RGB");
    detail::av_check(av_frame_make_writable(frame_), "av_frame_make_writable", path_);
    const std::uint8_t* src[1] = {rgb.data()};
    const int src_stride[1] = {3 * width_};
    sws_scale(sws_, src, src_stride, 0, height_, frame_->data, frame_->linesize);
    frame_->pts = frames_++;
    detail::av_check(avcodec_send_frame(encoder_, frame_), "encoding a frame", path_);
    drain();
  }

  // Flushes the encoder, writes the chapters and the index, and renames the file into place.
  void finish() {
    if (finished_) return;
    detail::av_check(avcodec_send_frame(encoder_, nullptr), "flushing the encoder", path_);
    drain();
    write_chapters();
    detail::av_check(av_write_trailer(format_), "writing the MP4 index", path_);
    avio_closep(&format_->pb);
    release();
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec)
      throw Error("video: cannot rename '" + tmp_.string() + "' to '" + path_.string() +
                  "': " + ec.message());
    finished_ = true;
  }

 private:
  void open() {
    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (!codec) codec = avcodec_find_encoder(AV_CODEC_ID_H264);
    if (!codec)
      throw Error("video '" + path_.string() + "': this libavcodec has no H.264 encoder "
                  "(Debian's libavcodec59 uses libx264)");
    detail::av_check(avformat_alloc_output_context2(&format_, nullptr, "mp4", tmp_.c_str()),
                     "avformat_alloc_output_context2", path_);
    stream_ = avformat_new_stream(format_, nullptr);
    if (!stream_) throw Error("video '" + path_.string() + "': avformat_new_stream failed");
    encoder_ = avcodec_alloc_context3(codec);
    if (!encoder_) throw Error("video '" + path_.string() + "': avcodec_alloc_context3 failed");
    encoder_->width = width_;
    encoder_->height = height_;
    encoder_->time_base = AVRational{1, options_.fps};
    encoder_->framerate = AVRational{options_.fps, 1};
    encoder_->pix_fmt = AV_PIX_FMT_YUV420P;
    encoder_->gop_size = 2 * options_.fps;
    encoder_->thread_count = options_.encoder_threads;
    if (format_->oformat->flags & AVFMT_GLOBALHEADER)
      encoder_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    if (std::string(codec->name) == "libx264") {
      av_opt_set(encoder_->priv_data, "preset", options_.preset.c_str(), 0);
      av_opt_set(encoder_->priv_data, "crf", std::to_string(options_.crf).c_str(), 0);
    }
    detail::av_check(avcodec_open2(encoder_, codec, nullptr), "opening the H.264 encoder", path_);
    detail::av_check(avcodec_parameters_from_context(stream_->codecpar, encoder_),
                     "avcodec_parameters_from_context", path_);
    stream_->time_base = encoder_->time_base;
    stream_->avg_frame_rate = encoder_->framerate;
    // The MP4 muxer makes its chapter track when the header is written, so the chapters exist
    // from here on; their times are set in finish().
    if (!options_.chapter_titles.empty()) {
      const auto n = options_.chapter_titles.size();
      format_->chapters = static_cast<AVChapter**>(av_calloc(n, sizeof(AVChapter*)));
      if (!format_->chapters) throw Error("video '" + path_.string() + "': out of memory");
      for (std::size_t k = 0; k < n; ++k) {
        auto* c = static_cast<AVChapter*>(av_mallocz(sizeof(AVChapter)));
        if (!c) throw Error("video '" + path_.string() + "': out of memory");
        format_->chapters[k] = c;
        format_->nb_chapters = static_cast<unsigned>(k + 1);
        c->id = static_cast<std::int64_t>(k);
        c->time_base = encoder_->time_base;
        av_dict_set(&c->metadata, "title", options_.chapter_titles[k].c_str(), 0);
      }
      chapter_start_.assign(n, -1);
      chapter_start_[0] = 0;
    }
    detail::av_check(avio_open(&format_->pb, tmp_.c_str(), AVIO_FLAG_WRITE),
                     "opening '" + tmp_.string() + "'", path_);
    detail::av_check(avformat_write_header(format_, nullptr), "writing the MP4 header", path_);
    frame_ = av_frame_alloc();
    packet_ = av_packet_alloc();
    if (!frame_ || !packet_) throw Error("video '" + path_.string() + "': out of memory");
    frame_->format = AV_PIX_FMT_YUV420P;
    frame_->width = width_;
    frame_->height = height_;
    detail::av_check(av_frame_get_buffer(frame_, 0), "av_frame_get_buffer", path_);
    sws_ = sws_getContext(width_, height_, AV_PIX_FMT_RGB24, width_, height_, AV_PIX_FMT_YUV420P,
                          SWS_BICUBIC, nullptr, nullptr, nullptr);
    if (!sws_) throw Error("video '" + path_.string() + "': sws_getContext failed");
  }

  void drain() {
    while (true) {
      const int rc = avcodec_receive_packet(encoder_, packet_);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      detail::av_check(rc, "receiving an encoded packet", path_);
      av_packet_rescale_ts(packet_, encoder_->time_base, stream_->time_base);
      packet_->stream_index = stream_->index;
      detail::av_check(av_interleaved_write_frame(format_, packet_), "writing a packet", path_);
    }
  }

  // Chapter k spans from its start to the next begun chapter's start (the last to the end);
  // chapters never begun are dropped.
  void write_chapters() {
    if (chapter_start_.empty()) return;
    std::vector<AVChapter*> kept;
    std::vector<long> starts;
    for (std::size_t k = 0; k < chapter_start_.size(); ++k) {
      if (chapter_start_[k] >= 0 && chapter_start_[k] < frames_) {
        kept.push_back(format_->chapters[k]);
        starts.push_back(chapter_start_[k]);
      } else {
        av_dict_free(&format_->chapters[k]->metadata);
        av_freep(&format_->chapters[k]);
      }
    }
    for (std::size_t k = 0; k < kept.size(); ++k) {
      format_->chapters[k] = kept[k];
      kept[k]->start = starts[k];
      kept[k]->end = k + 1 < kept.size() ? starts[k + 1] : frames_;
    }
    format_->nb_chapters = static_cast<unsigned>(kept.size());
  }

  void release() {
    if (sws_) sws_freeContext(sws_);
    sws_ = nullptr;
    av_frame_free(&frame_);
    av_packet_free(&packet_);
    avcodec_free_context(&encoder_);
    if (format_) {
      if (format_->pb) avio_closep(&format_->pb);
      avformat_free_context(format_);
      format_ = nullptr;
    }
  }

  std::filesystem::path path_, tmp_;
  int width_, height_;
  Mp4Options options_;
  AVFormatContext* format_ = nullptr;
  AVStream* stream_ = nullptr;
  AVCodecContext* encoder_ = nullptr;
  AVFrame* frame_ = nullptr;
  AVPacket* packet_ = nullptr;
  SwsContext* sws_ = nullptr;
  std::vector<long> chapter_start_;
  long frames_ = 0;
  bool finished_ = false;
};

// Decodes every frame of the video stream of `path`.
inline Mp4Info read_mp4_info(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path))
    throw Error("video '" + path.string() + "': no such file");
  AVFormatContext* format = nullptr;
  detail::av_check(avformat_open_input(&format, path.c_str(), nullptr, nullptr), "opening", path);
  AVCodecContext* decoder = nullptr;
  AVPacket* packet = nullptr;
  AVFrame* frame = nullptr;
  const auto cleanup = [&] {
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&decoder);
    avformat_close_input(&format);
  };
  try {
    detail::av_check(avformat_find_stream_info(format, nullptr), "reading stream info", path);
    const AVCodec* codec = nullptr;
    const int index = av_find_best_stream(format, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    detail::av_check(index, "finding a video stream", path);
    const AVStream* stream = format->streams[index];
    decoder = avcodec_alloc_context3(codec);
    packet = av_packet_alloc();
    frame = av_frame_alloc();
    if (!decoder || !packet || !frame) throw Error("video '" + path.string() + "': out of memory");
    detail::av_check(avcodec_parameters_to_context(decoder, stream->codecpar),
                     "avcodec_parameters_to_context", path);
    detail::av_check(avcodec_open2(decoder, codec, nullptr), "opening the decoder", path);
    Mp4Info info;
    info.width = decoder->width;
    info.height = decoder->height;
    info.codec = codec->name;
    if (stream->avg_frame_rate.den != 0) info.fps = av_q2d(stream->avg_frame_rate);
    if (format->duration > 0) info.duration_s = double(format->duration) / AV_TIME_BASE;
    const auto receive = [&] {
      while (true) {
        const int rc = avcodec_receive_frame(decoder, frame);
        if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
        detail::av_check(rc, "decoding a frame", path);
        if (frame->width != info.width || frame->height != info.height)
          throw Error("video '" + path.string() + "': a frame of another size");
        ++info.frames;
        av_frame_unref(frame);
      }
    };
    while (av_read_frame(format, packet) >= 0) {
      if (packet->stream_index == index) {
        const int rc = avcodec_send_packet(decoder, packet);
        av_packet_unref(packet);
        detail::av_check(rc, "sending a packet to the decoder", path);
        receive();
      } else {
        av_packet_unref(packet);
      }
    }
    detail::av_check(avcodec_send_packet(decoder, nullptr), "flushing the decoder", path);
    receive();
    for (unsigned k = 0; k < format->nb_chapters; ++k) {
      const AVChapter* c = format->chapters[k];
      const AVDictionaryEntry* title = av_dict_get(c->metadata, "title", nullptr, 0);
      info.chapters.push_back({title ? title->value : "", double(c->start) * av_q2d(c->time_base),
                               double(c->end) * av_q2d(c->time_base)});
    }
    cleanup();
    return info;
  } catch (...) {
    cleanup();
    throw;
  }
}

}  // namespace codex
