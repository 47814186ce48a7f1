#include "protocol/protocol_error.h"

#include "protocol/json_fields.h"

namespace mcvr::protocol {
namespace {

constexpr NameTable<ErrorCode, 9> kNames = {{
    {ErrorCode::BadMessage, "bad_message"},
    {ErrorCode::BadRequest, "bad_request"},
    {ErrorCode::NotFound, "not_found"},
    {ErrorCode::LimitExceeded, "limit_exceeded"},
    {ErrorCode::Busy, "busy"},
    {ErrorCode::Timeout, "timeout"},
    {ErrorCode::PreprocessFailed, "preprocess_failed"},
    {ErrorCode::ShuttingDown, "shutting_down"},
    {ErrorCode::Internal, "internal"},
}};

}  // namespace

std::string_view errorCodeName(ErrorCode code) {
    return nameIn(kNames, code);
}

std::string errorCodeNames() {
    return namesIn(kNames);
}

ErrorCode parseErrorCode(std::string_view name) {
    return valueIn(kNames, name, "error code");
}

}  // namespace mcvr::protocol
