#pragma once
/// Reads a host manifest (deploy/hosts/*.pbtxt, schema idl/proto/hosts.proto).
#include <string>

#include "common/host_manifest.hpp"
#include "idl/proto/scenario_loader.hpp"

namespace swarm {

/// @param robots the mission's robot count: every robot 0..robots-1 must have exactly one host.
/// @throws ScenarioError naming the file, line and field of what is wrong.
HostManifest parse_host_manifest(const std::string& text, const std::string& source, int robots);
/// @throws ScenarioError if the file cannot be read or is invalid.
HostManifest load_host_manifest(const std::string& path, int robots);

}  // namespace swarm
