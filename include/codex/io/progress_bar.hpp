// A one-line progress bar on stderr: redrawn in place on a terminal, every 10 % otherwise (a log
// file gets ten lines, not thousands).
//
//   ProgressBar bar("PPO training", 120);
//   bar.show(done, "mean return 0.43");
//   bar.finish("mean return 0.61, 523 s");
#pragma once

#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <string>
#include <utility>

namespace codex::io {

class ProgressBar {
 public:
  ProgressBar(std::string label, long total)
      : label_(std::move(label)), total_(std::max(1L, total)), tty_(isatty(2)) {
    show(0, "");
  }
  void show(long done, const std::string& note) {
    const int percent = static_cast<int>(100 * std::min(done, total_) / total_);
    if (!tty_ && (percent < next_percent_ || (done >= total_ && note.empty()))) return;
    next_percent_ = (percent / 10 + 1) * 10;
    const int width = 30, filled = percent * width / 100;
    std::cerr << (tty_ ? "\r" : "") << "  " << label_ << " [" << std::string(filled, '#')
              << std::string(width - filled, '.') << "] " << percent << "% " << note
              << (tty_ ? "\033[K" : "\n") << std::flush;
  }
  void finish(const std::string& note) {
    next_percent_ = 0;  // always draw the final state, once
    show(total_, note);
    if (tty_) std::cerr << "\n";
  }

 private:
  std::string label_;
  long total_;
  bool tty_;
  int next_percent_ = 0;
};

}  // namespace codex::io
