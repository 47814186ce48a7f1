#include "protocol/api_error.h"

#include <nlohmann/json.hpp>

#include "protocol/json_fields.h"

namespace mcvr::protocol {
namespace {

struct Entry {
    std::string_view name;
    int status;
};

constexpr std::pair<ApiError, Entry> kErrors[] = {
    {ApiError::BadRequest, {"bad_request", 400}},
    {ApiError::BadTarget, {"bad_target", 400}},
    {ApiError::BadParameter, {"bad_parameter", 400}},
    {ApiError::BadName, {"bad_name", 400}},
    {ApiError::BadHash, {"bad_hash", 400}},
    {ApiError::BadIdentifier, {"bad_identifier", 400}},
    {ApiError::BadMessage, {"bad_message", 400}},
    {ApiError::Unauthorized, {"unauthorized", 401}},
    {ApiError::ForbiddenOrigin, {"forbidden_origin", 403}},
    {ApiError::TooManyClouds, {"too_many_clouds", 403}},
    {ApiError::TicketExpired, {"ticket_expired", 403}},
    {ApiError::TicketRevoked, {"ticket_revoked", 403}},
    {ApiError::NotFound, {"not_found", 404}},
    {ApiError::MethodNotAllowed, {"method_not_allowed", 405}},
    {ApiError::NotAcceptable, {"not_acceptable", 406}},
    {ApiError::BodyTooLarge, {"body_too_large", 413}},
    {ApiError::RangeNotSatisfiable, {"range_not_satisfiable", 416}},
    {ApiError::MisdirectedRequest, {"misdirected_request", 421}},
    {ApiError::UpgradeRequired, {"upgrade_required", 426}},
    {ApiError::TooManyRequests, {"too_many_requests", 429}},
    {ApiError::HeaderTooLarge, {"header_too_large", 431}},
    {ApiError::BuildFailed, {"build_failed", 500}},
    {ApiError::Internal, {"internal", 500}},
    {ApiError::NotImplemented, {"not_implemented", 501}},
    {ApiError::TooManyConnections, {"too_many_connections", 503}},
    {ApiError::NotReady, {"not_ready", 503}},
    {ApiError::Busy, {"busy", 503}},
    {ApiError::DeadlineExceeded, {"deadline_exceeded", 503}},
    {ApiError::ShuttingDown, {"shutting_down", 503}},
    {ApiError::CacheFull, {"cache_full", 507}},
};

const Entry& entryOf(ApiError code) {
    for (const auto& [c, entry] : kErrors)
        if (c == code) return entry;
    return kErrors[std::size(kErrors) - 1].second;  // unreachable for a valid code
}

}  // namespace

std::string_view apiErrorName(ApiError code) {
    return entryOf(code).name;
}

int apiErrorStatus(ApiError code) {
    return entryOf(code).status;
}

std::string apiErrorBody(ApiError code, std::string_view message) {
    const json body = {{"error", {{"code", apiErrorName(code)}, {"message", message}}}};
    return dumpJson(body) + "\n";
}

std::optional<ApiErrorReply> parseApiErrorBody(std::string_view body) {
    const json j = json::parse(body.begin(), body.end(), nullptr, false);
    if (!j.is_object() || !j.contains("error") || !j["error"].is_object()) return std::nullopt;
    const json& e = j["error"];
    if (!e.contains("code") || !e["code"].is_string()) return std::nullopt;
    ApiErrorReply reply;
    reply.code = e["code"].get<std::string>();
    if (e.contains("message") && e["message"].is_string())
        reply.message = e["message"].get<std::string>();
    return reply;
}

}  // namespace mcvr::protocol
