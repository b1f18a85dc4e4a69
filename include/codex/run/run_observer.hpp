// How a task run's stages show their progress (RunObserver), and the observer codex's programs use:
// a progress bar per stage on stderr (io/progress_bar.hpp), message lines indented under it,
// warnings named after the program. A test or a library user that wants silence passes none.
#pragma once

#include <codex/io/progress_bar.hpp>

#include <iostream>
#include <optional>
#include <string>
#include <utility>

namespace codex::run {

// How the stages show progress: a stage begins a bar with a label and a total, shows how far it
// is, and finishes it with a note; message() is a line of its own. Every method does nothing
// unless overridden.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void begin(const std::string& /*label*/, long /*total*/) {}
  virtual void show(long /*done*/, const std::string& /*note*/) {}
  virtual void finish(const std::string& /*note*/) {}
  virtual void message(const std::string& /*line*/) {}
  virtual void warning(const std::string& /*line*/) {}
};

class ProgressBarObserver final : public RunObserver {
 public:
  // `program` names the warnings ("codex-demo: not resuming: ...").
  explicit ProgressBarObserver(std::string program) : program_(std::move(program)) {}
  void begin(const std::string& label, long total) override {
    // Labels padded to one width, so that the bars of the stages line up.
    bar_.emplace(
        label + std::string(label.size() < kLabelWidth ? kLabelWidth - label.size() : 0, ' '),
        total);
  }
  void show(long done, const std::string& note) override {
    if (bar_) bar_->show(done, note);
  }
  void finish(const std::string& note) override {
    if (bar_) bar_->finish(note);
    bar_.reset();
  }
  void message(const std::string& line) override {
    std::cerr << (bar_ ? "\n" : "") << "  " << line << "\n";
  }
  void warning(const std::string& line) override { std::cerr << program_ << ": " << line << "\n"; }

 private:
  static constexpr std::size_t kLabelWidth = 19;
  std::string program_;
  std::optional<io::ProgressBar> bar_;
};

}  // namespace codex::run
