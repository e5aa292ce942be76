#include "tsfsl/converters/ImportError.hpp"

#include <utility>

namespace tsfsl {

namespace {

std::string formatMessage(const std::filesystem::path& file, ImportError::Where where,
                          std::int64_t position, const std::string& what) {
    std::string msg = file.string();
    switch (where) {
    case ImportError::Where::Line:
        msg += ':';
        msg += std::to_string(position);
        msg += ": ";
        break;
    case ImportError::Where::Byte:
        msg += ": byte ";
        msg += std::to_string(position);
        msg += ": ";
        break;
    case ImportError::Where::File:
        msg += ": ";
        break;
    }
    msg += what;
    return msg;
}

} // namespace

ImportError::ImportError(std::filesystem::path file, Where where, std::int64_t position,
                         std::string what)
    : std::runtime_error(formatMessage(file, where, position, what)), file_(std::move(file)),
      where_(where), position_(where == Where::File ? 0 : position), detail_(std::move(what)) {}

} // namespace tsfsl
