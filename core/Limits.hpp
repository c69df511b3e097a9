#pragma once
// One maximum per quantity, used by every reader of that quantity: project files, the CLI's
// option ranges, the studio's controls and the algorithms' own checks (docs/CONVENTIONS.md,
// "Limits").
namespace relievo::limits {

// Image sides (per side; loaders and render sizes).
inline constexpr int maxImageSide = 16384;
// Median-cut lights sampled from a probe (CLI --lights/--count, the Probe panel, projects).
inline constexpr int maxMedianCutLights = 4096;
// Lights a saved light set may hold. The renderer keeps lights in a shader storage buffer, so
// this is a sanity bound on files, not a GPU limit.
inline constexpr int maxLightSetSize = 16384;
// Steps of any kind in one search (linear, secant, iterations, cone steps).
inline constexpr int maxStepCount = 1024;
// Binary search halvings: past 30 a float texture coordinate no longer changes.
inline constexpr int maxBinarySteps = 30;
// Worker threads a job may ask for.
inline constexpr int maxThreads = 1024;

}  // namespace relievo::limits
