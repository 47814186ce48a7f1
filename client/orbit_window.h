#pragma once
// The --window display of a view that the user turns by dragging:
// the stream runs on a thread of its own while this thread answers the
// window, draws the OrbitView's frames and shows them, so that the view
// keeps moving however long a frame of the stream takes to arrive.

#include <chrono>
#include <optional>
#include <string>

#include "client/image_window.h"
#include "client/orbit_view.h"
#include "client/progressive_view.h"
#include "client/received_chunks.h"
#include "client/view_session.h"

namespace mcvr::client {

class OrbitWindow {
  public:
    /// `chunks` is the store the session keeps its chunks in.
    OrbitWindow(ImageWindow& window, const ReceivedChunks& chunks, const ViewSettings& settings,
                double frameBudgetSeconds, std::string volume);

    /// Runs the session on another thread until it ends, answering the
    /// window meanwhile; returns its result or rethrows what it threw.
    SessionResult stream(ViewSession& session);
    /// Once the stream has ended: draws every chunk held at the current
    /// view and shows it; shaded and depth-cued views then show `onePass`'s
    /// image whenever the view comes to rest (OrbitView::setOnePass).
    void complete(OnePassImage onePass);
    /// Answers drags (and refines) until the user closes the window.
    void untilClosed();

    /// The view shown now (the one asked for until a drag turns it).
    ViewParams view() const;
    /// The samples the image shown holds.
    uint64_t samples() const;
    DragRecord drags() const;

  private:
    bool haveCloud();
    void step(double waitSeconds);
    void show();

    ImageWindow& window_;
    const ReceivedChunks& chunks_;
    ViewSettings settings_;
    double budget_;
    std::string volume_;
    std::optional<OrbitView> orbit_;
    std::chrono::steady_clock::time_point lastMotion_{};
    /// A held pointer that has not moved for this long counts as still.
    static constexpr std::chrono::milliseconds kRest{150};
};

}  // namespace mcvr::client
