#include "server/cache/cloud_download.h"

#include "server/net/byte_range.h"
#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

template <class Message>
void setCloudHeaders(Message& m, const std::string& etag, std::string_view cacheControl) {
    m.set(beast_http::field::server, "mcvr-server");
    m.set(beast_http::field::etag, etag);
    m.set(beast_http::field::cache_control, cacheControl);
    m.set(beast_http::field::accept_ranges, "bytes");
}

std::string_view trimmed(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

}  // namespace

bool noneMatchHits(std::string_view ifNoneMatch, std::string_view etag) {
    size_t begin = 0;
    while (begin <= ifNoneMatch.size()) {
        size_t end = ifNoneMatch.find(',', begin);
        if (end == std::string_view::npos) end = ifNoneMatch.size();
        std::string_view tag = trimmed(ifNoneMatch.substr(begin, end - begin));
        if (tag == "*") return true;
        if (tag.substr(0, 2) == "W/") tag.remove_prefix(2);  // If-None-Match compares weakly
        if (tag == etag) return true;
        begin = end + 1;
    }
    return false;
}

Response cloudDownload(const Request& request, const std::string& hash, const CloudFile& file,
                       std::string_view cacheControl) {
    const std::string etag = "\"" + hash + "\"";
    if (auto inm = request.find(beast_http::field::if_none_match);
        inm != request.end() && noneMatchHits(inm->value(), etag)) {
        EmptyResponse notModified{beast_http::status::not_modified, request.version()};
        setCloudHeaders(notModified, etag, cacheControl);
        return notModified;
    }
    OpenFile opened(file.path);
    const uint64_t size = opened.size();
    if (size != file.stamp.size) {
        HttpError changed(ApiError::NotReady,
                          "the cloud " + hash + " changed on disk and is being checked again");
        changed.retryAfter = 1;
        throw changed;
    }
    RangeRequest range;
    const auto rangeField = request.find(beast_http::field::range);
    const auto ifRange = request.find(beast_http::field::if_range);
    // If-Range with another validator means "the copy I hold is stale": send it all.
    if (rangeField != request.end() && (ifRange == request.end() || ifRange->value() == etag))
        range = parseRange(rangeField->value(), size);
    if (range.kind == RangeRequest::Kind::Unsatisfiable) {
        StringResponse r = errorResponse(ApiError::RangeNotSatisfiable,
                                         "the range '" + std::string(rangeField->value()) +
                                             "' holds no byte of the " + std::to_string(size) +
                                             "-byte cloud " + hash);
        r.set(beast_http::field::content_range, "bytes */" + std::to_string(size));
        return r;
    }
    const bool partial = range.kind == RangeRequest::Kind::Partial;
    FileResponse res{partial ? beast_http::status::partial_content : beast_http::status::ok,
                     request.version()};
    setCloudHeaders(res, etag, cacheControl);
    res.set(beast_http::field::content_type, "application/octet-stream");
    res.body().file = std::move(opened);
    res.body().offset = partial ? range.range.first : 0;
    res.body().length = partial ? range.range.length : size;
    if (partial) {
        const uint64_t last = range.range.first + range.range.length - 1;
        res.set(beast_http::field::content_range, "bytes " + std::to_string(range.range.first) +
                                                      "-" + std::to_string(last) + "/" +
                                                      std::to_string(size));
    }
    res.prepare_payload();
    return res;
}

}  // namespace mcvr::server
