#pragma once
// A Beast body that sends one byte range of an open file: what a cloud
// download with a Range header needs (Boost 1.81's file_body always starts
// at byte 0). The file is read with pread in 32 KiB pieces, so a response
// holds one small buffer however large the range.

#include <cstdint>
#include <filesystem>
#include <utility>

#include <boost/asio/buffer.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/optional.hpp>

namespace mcvr::server {

/// A read-only file descriptor that closes itself.
class OpenFile {
  public:
    OpenFile() = default;
    /// Opens `path` for reading; throws Error naming the file and the reason.
    explicit OpenFile(const std::filesystem::path& path);
    OpenFile(OpenFile&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
    OpenFile& operator=(OpenFile&& other) noexcept;
    OpenFile(const OpenFile&) = delete;
    OpenFile& operator=(const OpenFile&) = delete;
    ~OpenFile();

    int fd() const { return fd_; }
    /// Bytes in the file now.
    uint64_t size() const;

  private:
    int fd_ = -1;
};

struct FileRangeBody {
    /// The bytes [offset, offset + length) of `file`.
    struct value_type {
        OpenFile file;
        uint64_t offset = 0;
        uint64_t length = 0;
    };

    static uint64_t size(const value_type& body) { return body.length; }

    class writer {
      public:
        using const_buffers_type = boost::asio::const_buffer;

        template <bool isRequest, class Fields>
        writer(boost::beast::http::header<isRequest, Fields>&, value_type& body)
            : body_(body), position_(body.offset), remaining_(body.length) {}

        void init(boost::beast::error_code& ec) { ec = {}; }
        boost::optional<std::pair<const_buffers_type, bool>> get(boost::beast::error_code& ec);

      private:
        value_type& body_;
        uint64_t position_;
        uint64_t remaining_;
        char buffer_[32 * 1024];
    };
};

}  // namespace mcvr::server
