#pragma once
/// The first error Protobuf's text-format parser reports, as "FILE:LINE:COLUMN: what"
/// (the scenario and the host manifest loaders).
#include <google/protobuf/io/tokenizer.h>

#include <string>

namespace swarm {

class FirstParseError final : public google::protobuf::io::ErrorCollector {
 public:
  explicit FirstParseError(std::string source) : source_(std::move(source)) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column, const std::string& message) override {
    if (first_.empty()) first_ = source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
  const std::string& first() const { return first_; }

 private:
  std::string source_;
  std::string first_;
};

}  // namespace swarm
