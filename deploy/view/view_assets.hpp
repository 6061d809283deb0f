#pragma once
/// The live view's page (web/index.html, web/view.js), built into the binary
/// (embed_assets.cmake writes view_assets.cpp from them).
namespace swarm::view_assets {
extern const char* const kIndexHtml;
extern const char* const kViewJs;
}  // namespace swarm::view_assets
