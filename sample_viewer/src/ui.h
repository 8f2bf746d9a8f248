// animz-view: the Dear ImGui control panel: clips, playback, display, compression, stats, the error and bit
// rate strip and the heat legend. Drawn the same in the window and (with --ui) in headless frames.
#pragma once

#include "app.h"

namespace animz::view {

// Draws the panel into the current ImGui frame; may change app (clip, time, settings, lossy source). Records
// the panel's right edge in app.panel_right when it is docked on the left, else 0.
void draw_panel(App& app);

// The inset draw_panel's last placement asks for: the panel's right edge, when the frame is wide enough that
// the character still fits beside it.
int panel_inset(const App& app);

// "0.0421 mm" from metres.
std::string format_mm(double metres);

}  // namespace animz::view
