#pragma once
// The whole wire contract between the mcvr server and its clients, for both
// ends to include: the protocol version and handshake, the JSON control
// messages each side sends and the binary chunk frames that carry a cloud.
// README.md in this folder describes the exchange; the headers below are
// its only definition.

#include "protocol/chunk_frame.h"      // binary frames: header, encode, bounded decode
#include "protocol/chunk_layout.h"     // chunk boundaries a stream starts and ends on
#include "protocol/client_messages.h"  // hello, stream, ack, pause, resume, set_stop, stop
#include "protocol/cloud_id.h"         // the content hash as hex and as 16 bytes
#include "protocol/limits.h"           // every cap a decoder checks
#include "protocol/protocol_error.h"   // ProtocolError and the error codes
#include "protocol/server_messages.h"  // welcome, version_mismatch, cloud, progress, done, error
#include "protocol/stop_rule.h"        // sample count or target error
#include "protocol/version.h"          // version, magics, compatibility rule
