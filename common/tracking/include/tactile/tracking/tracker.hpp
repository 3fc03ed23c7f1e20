#pragma once
// Frame-to-frame marker tracking against a reference.
//
// Reference: markers are detected on the whole first frame (plus the holes of their lattice, searched
// where a lattice step from a candidate lands on none), then followed through the next
// reference_frames - 1 frames; a marker is kept if it was found in most of them and never moved more
// than max_reference_motion px from its mean (the scene behind the clear gel moves, markers do not),
// and if it is not closer than half the median marker spacing to a stronger marker, and if it sits on the
// lattice (at least two other markers at 0.85..1.3 spacings, or one lattice step from such a marker: readmit_fraction;
// spots of the scene between markers do not) and
// on its site of the lattice (within lattice_fraction spacings of where its neighbours put it; else the steady
// candidate at the site replaces it, or none).
// The reference position is the mean over the frames.
//
// Tracking, per frame, reading only small windows around predictions:
//  1. predict each marker at its last position plus its last step (constant velocity);
//  2. refine it within search_fraction * spacing of the prediction (see MarkerDetector::refine);
//  3. gating: the step must agree with the fit of the found neighbours' steps (quadratic or affine, see
//     quadratic_fits) within gate_fraction * spacing;
//  4. growth: markers not found are searched again where the affine fit of their found neighbours'
//     displacements puts them, in rounds (the found ones help the next round), never on a blob a found
//     neighbour holds (a patch that moved too far for step 1, e.g. the release of a twist);
//  4b. markers still missing are searched where each found neighbour's own displacement puts them, and taken as a
//     clean disc displaced like at least two neighbours (a two-sided field: a marker that crossed a crease);
//  5. one-to-one: two markers ending closer than half the spacing (one blob) -> the one farther from its
//     prediction is dropped for this frame;
//  5b. a marker tracked in the last frame and missed now is searched with the relaxed tests near its prediction
//     (dark clutter touching it): tracked, left out of its neighbours' fits (relaxed_tracking), in the field
//     (relaxed_in_field); a marker not tracked in the last frame too, when its edge fits a circle (relaxed_edge_rms;
//     with fewer agreeing rays where its neighbours' fit puts it, relaxed_near_fraction);
//  6. markers not found are filled from the affine fit of their found neighbours' displacements and
//     flagged; they are searched again next frame (recovery).
//  7. consistency: markers whose displacement disagrees with their neighbours' fit are replaced by the fit
//     in field_positions() (they stay tracked), and counted lost when far off (lost_fraction) unless verified
//     (verify_lost: a marker found where the fit puts it takes the track over; a smooth step keeps it); a track
//     that slid over the last drift_frames frames while its neighbours stood is never excused (drift_frames);
//     one that correlates with the marker's disc at trusted_ncc or better (if its edge was clean when it joined the
//     reference), or shows its marker's edge circle (trusted_edge_radius), stays in the field unless far off; one
//     excused by its neighbours' spread whose blob's edge radius is not its marker's is replaced (excused_edge_px); one
//     kept for moving with the gel whose edge radius is not its marker's is lost (kept_edge_radius, a scene dot); one
//     far off but displaced like at least two of its neighbours, correlating at neighbour_ncc, is kept (one side of a
//     crease, where the fit straddles it), and so is one far off that moves with coherent_neighbours of its nearest
//     (a band under a rolling edge);
//  8. wide search: an untracked marker whose neighbours are all tracked on a moved gel is searched up to
//     wide_fraction spacings from their fit (as far as their residuals excuse); the only free, well-correlated blob
//     there, followed steadily for wide_frames frames, becomes its track (a marker under a sharp tip).
//  9. adoption: the reference lattice's holes (markers missing from it; with adopt_outer also sites one step beyond
//     its edge) are searched while the gel around them is still; a marker found there steadily joins the reference
//     (appended, see adopt_markers), after adopt_fast_frames frames when its rest estimates agree within
//     adopt_fast_px (adopt_near_frames when they lie on its lattice site; the last adopt_fast_frames of them alone,
//     adopt_slide_fraction), else after reference_frames; on a moving gel where the neighbours' fit moves the hole's
//     lattice site, after adopt_moving_frames frames (adopt_moving_frames).
//  9b. reference repair: where the gel around a marker stands, a steady offset from its neighbours' displacement with a
//     clean edge, nearer its lattice site, moves its reference (repair_frames).
// If fewer than half the markers are found the whole frame is searched and a global shift voted between
// detections and predictions (status Jump when that recovers them); if fewer than covered_fraction are
// found the sensor is taken as covered: positions are held and searched again next frame.
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tactile/tracking/detector.hpp"

namespace tactile::tracking {

enum class TrackingStatus : uint8_t {
  NoReference = 0,  // reference being taken (or no markers found to take it)
  Ok = 1,
  Covered = 2,   // (almost) no markers visible: positions held
  Jump = 3,      // a sudden large motion of the marker set (recovered by a whole-frame search, or a big step)
  BadInput = 4,  // the frame was unusable (empty, wrong type or size); nothing changed
};
/// "no_reference", "ok", "covered", "jump", "bad_input".
std::string_view status_name(TrackingStatus s);

struct TrackerOptions {
  /// Frames over which the reference is taken (>= 1).
  int reference_frames = 10;
  /// Markers moving more than this (px) from their mean during the reference frames are dropped.
  float max_reference_motion = 1.0f;
  /// Markers missed in more than this fraction of the reference frames are dropped.
  float max_reference_misses = 0.3f;
  /// Fewer markers than this in the reference: no reference (retried on the next frames).
  int min_markers = 4;
  /// Search radius around the prediction, as a fraction of the median marker spacing.
  float search_fraction = 0.3f;
  /// Largest disagreement of a marker's step with the fit of its found neighbours' steps, fraction of the
  /// spacing.
  float gate_fraction = 0.25f;
  /// Below this fraction of markers found, the sensor counts as covered.
  float covered_fraction = 0.2f;
  /// Below this fraction found, a whole-frame search for a global shift is tried.
  float reacquire_fraction = 0.5f;
  /// A median step above this fraction of the spacing is reported as Jump.
  float jump_fraction = 0.4f;
  /// Neighbours used for gating, filling and the consistency check.
  int neighbours = 6;
  /// Consistency check of the field: a tracked marker whose displacement departs from the affine fit of
  /// its neighbours' by more than max(outlier_px * width / 640, 3 x the neighbours' own departures) is
  /// replaced by that fit in field_positions() (scene clutter touching a marker biases it). 0: off.
  float outlier_px = 0.4f;
  /// A tracked marker departing from that fit by more than this fraction of the spacing has left its
  /// marker (onto scene clutter or a neighbour): it is counted lost, estimated from the fit and searched
  /// again there.
  float lost_fraction = 0.3f;
  /// Gating and the consistency check fit a quadratic to the 2 x `neighbours` nearest markers (true) or
  /// an affine map to the `neighbours` nearest (false).
  bool quadratic_fits = true;
  /// Complete the lattice of reference candidates: where a basis step from a candidate lands on no
  /// candidate, search the first reference frame there (markers beside dark clutter that the full-frame
  /// detector's shape tests reject); what is found is tested like every candidate.
  bool complete_lattice = true;
  /// A steady reference candidate with fewer than two neighbours about one spacing away (a corner or the outer ring
  /// of the lattice beside a marker hidden by clutter, a marker beside a hidden patch) stays in the reference when it
  /// lies within this fraction of the spacing of one lattice step (a basis step or a diagonal one) from a marker that
  /// passed that test. 0: off (dropped).
  float readmit_fraction = 0.1f;
  /// A reference marker more than this fraction of the spacing from its lattice site (where its nearest
  /// neighbours, one lattice step away, put it) is a scene spot taken for a marker that the detector missed or
  /// suppressed as the weaker of the two: it is replaced by the steady candidate at the site, if there is one,
  /// else dropped (the site is then a hole, searched for adoption). 0: off.
  float lattice_fraction = 0.15f;
  /// Adopt markers missing from the reference later: the lattice's holes (markers beside dark clutter while
  /// the reference was taken, whose position the clutter sliding past biased) are searched while the gel
  /// around them is still; a marker found there steadily (its position minus its neighbours' displacement
  /// within max_reference_motion of its mean) for reference_frames frames in a row joins the reference
  /// (appended; marker_set_version() increases, reference_version() does not: the markers already there keep
  /// their reference, so fields before and after stay comparable).
  bool adopt_markers = true;
  /// The gel around a hole counts as still for the adoption while its tracked neighbours moved less than this
  /// (px x width / 640, median) from their reference positions.
  float adopt_still_px = 2.0f;
  /// A hole's marker found adopt_fast_frames frames in a row with all its rest estimates within adopt_fast_px
  /// of their mean is adopted then, without waiting for reference_frames frames (a marker hidden by clutter while
  /// the reference was taken, seen clearly after it). 0: off.
  int adopt_fast_frames = 5;
  float adopt_fast_px = 0.5f;
  /// Adoption on a moving gel (the gel around the hole moved adopt_still_px or more; a contact started before the
  /// still test could see the marker): the hole's marker is searched where its tracked neighbours' fit (quadratic
  /// where they surround it, else affine) moves its lattice site; a disc correlating at adopt_moving_ncc or better
  /// found there (within lattice_fraction spacings), held by no neighbour, adopt_moving_frames frames in a row with
  /// every rest estimate (position minus the fit's displacement) within adopt_fast_px of their mean and that mean
  /// within lattice_fraction spacings of the site, is adopted at that mean (a spot of the scene standing while the
  /// gel moves drifts against the fit); at the site instead where, in any of those frames, the median of the tracked
  /// neighbours' residuals from their own neighbours' fit (MarkerCheckInfo::residual) was above
  /// adopt_moving_residual_px (x width / 640; 0: never): the fit does not follow the field there, and the rest
  /// estimates were seen 2-5 px off in such fields at 640x480. Acceptance with adopt_outer (640x480 | 320x240 slip:
  /// field RMSE, tracked, swaps): 0.420 px, 96.83 %, 0 | 0.230 px, 98.77 %, 1 without both; 0.403 px, 97.70 %, 0 |
  /// 0.228 px, 99.05 %, 1 with both (docs/tracking.md). 0: off.
  int adopt_moving_frames = 3;
  float adopt_moving_ncc = 0.8f;
  float adopt_moving_residual_px = 1.0f;
  /// Holes beyond the lattice's edge too: one basis step outward from a reference marker with fewer than two reference
  /// markers within 1.3 spacings (a row or column hidden by the scene while the reference was taken: 640x480 stable
  /// seed 3003's top rows and left column), searched like the others; and one basis step from each adopted marker
  /// where there is no marker or hole yet (a second hidden row beyond the first). false: off.
  bool adopt_outer = true;
  /// Before a track is counted lost (lost_fraction), it is verified: a marker found where its neighbours' fit
  /// puts it, held by no neighbour, takes the track over (the track had left it); nothing there, on a patch that
  /// is not still, with a step this frame within keep_step_fraction spacings of its neighbours' steps' fit, the
  /// track is kept (tracked and in the field: a field steeper than the fit, such as a twist along an edge); a track
  /// with such a step moves to a free marker at the fit only if it correlates better with the disc than its own
  /// blob. Otherwise lost as before. A track as far off the fit but excused by its neighbours' spread whose step
  /// disagrees with theirs is verified too (re-found only: otherwise it stays as it is).
  bool verify_lost = true;
  float keep_step_fraction = 0.05f;
  /// Each marker's edge radius (the radial edges' circle, DetectorOptions::radial_edges) is measured when it joins the
  /// reference (the last reference frame, or the frame it is adopted; where its edge is clean). A track the
  /// verification would keep because it moves with the gel (keep_step_fraction) is counted lost instead when its blob's
  /// edge radius differs from its marker's by more than this fraction: a round dark dot of the scene moving about as
  /// fast as the gel (translational slip seed 1 at 640x480: a track 10-16 px off its marker for 6 frames on a dot of
  /// edge radius 6.4 px against the marker's 5.7). Measured at 0.05 / 0.08 / 0.1: the same, 640x480 field RMSE 0.315 ->
  /// 0.300 px. 0: off.
  float kept_edge_radius = 0.1f;
  /// A track that moved more than drift_fraction spacings over the last drift_frames frames (tracked in all) while
  /// its neighbours tracked as long moved less than drift_still_px (x width / 640, median) slides with the scene
  /// over a still gel: never excused by its neighbours' spread (replaced in the field, lost when far). 0: off.
  int drift_frames = 10;
  float drift_still_px = 1.0f;
  float drift_fraction = 0.2f;
  /// A tracked marker that the consistency check would replace (off its neighbours' fit, but less than
  /// lost_fraction spacings, and not sliding over a still gel) stays in the field when its disc correlation
  /// (Detection::score) is at least this: a clean marker is measured better than the fit predicts it where the
  /// field is steeper than the fit. Not for a marker whose edge was not clean when it joined the reference (measured
  /// for kept_edge_radius / trusted_edge_radius): a spot of the scene may have stood for it then, and its reference be
  /// several px off, which the track's correlation does not show (640x480 rotational slip seed 1001: 4.3 px off for 17
  /// frames; field RMSE 0.258 -> 0.256 px, 320x240 unchanged). 0: off (replaced as before).
  float trusted_ncc = 0.9f;
  /// A track more than this (px x width / 640) off its neighbours' fit but excused by their spread (3 x their own
  /// residuals: a steep field, where the fit is off too) is replaced by the fit in the field when its blob's edge
  /// radius differs from its marker's by more than kept_edge_radius: a round spot of the scene taken by the track,
  /// which a twisting or pressed patch's spread excuses (640x480 rotational slip seed 1001: a track 4-6 px off its
  /// marker for 15 frames, 2-4.5 px off its fit). 640x480 field RMSE 0.267 -> 0.258 px at 0.4 / 0.8 / 1.0 px, 0.259
  /// at 1.5 / 2.5; 320x240 slip unchanged (0.162 px). Costs one refine per such track. 0: off.
  float excused_edge_px = 1.0f;
  /// Likewise, a track the consistency check would replace stays in the field (Trusted) when its blob shows a clean
  /// edge circle (20 of 24 rays or more, RMS at most 0.03 r) whose radius is within this fraction of its marker's
  /// (measured when it joined the reference, see kept_edge_radius): the marker's own edge, which clutter biasing the
  /// track would change. (Of the tracks replaced at 640x480, half were within 1 px of their marker, a quarter more than
  /// 4 px off.) Measured at 0.02 / 0.03 / 0.05: 640x480 field RMSE 0.300 -> 0.294 / 0.294 / 0.295 px, 320x240 slip
  /// 0.174 -> 0.169 / 0.168 / 0.169 px; tracked share and swaps unchanged. 0: off.
  float trusted_edge_radius = 0.03f;
  /// Markers still missing after the growth are searched where each found neighbour's displacement puts them (a
  /// two-sided field: the crease of a thin edge pressed into the gel, which a marker crosses when the edge moves);
  /// taken when the disc correlates at least this and at least two found neighbours are displaced like it (within
  /// search_fraction spacings). A track far off its neighbours' fit but displaced like two of them, correlating at
  /// least this, is kept (MarkerCheck::Kept). 0: off.
  float neighbour_ncc = 0.9f;
  /// A marker tracked in the last frame that the detector's tests miss (dark clutter touching it) is searched again
  /// with the relaxed tests (MarkerDetector::refine relaxed) within half the search radius of its prediction. Found
  /// so, it stays tracked, but is left out of the fits the consistency check makes of its neighbours (and of the field
  /// without relaxed_in_field). false: off.
  bool relaxed_tracking = true;
  /// Tracks found by the relaxed tests are in the field like any other (the consistency check decides; they stay out of
  /// their neighbours' fits). false: left out of the field (their neighbours' fit there), which was better before the
  /// radial edges: now their displacement errors are 0.75 px RMS against 1.21 px for the fit (640x480, 2337
  /// marker-frames), and the field RMSE 0.255 -> 0.253 px at 640x480, 0.162 -> 0.152 px at 320x240 slip (0 swaps).
  bool relaxed_in_field = true;
  /// With relaxed_tracking, a marker NOT tracked in the last frame (lost, or never found since the reference) is
  /// searched with the relaxed tests too, and taken when the radial edges (DetectorOptions::radial_edges) fit a circle
  /// to its edge, 16 of the 24 rays or more agreeing, with an RMS of at most this fraction of the marker radius (with
  /// the adoption on a moving gel, a blob at the image's edge with 13 agreeing rays and 0.033 r was taken 11 px from
  /// its marker; 14 / 16 / 18 rays: 99.263 / 99.257 / 99.243 % tracked at 320x240, 0 swaps): a marker touched by
  /// clutter keeps most of its round edge, a scene spot or a merged blob does not (relaxed finds of markers tracked in
  /// the last frame: median 0.03 r, p95 0.05 r at 320x240; the one relaxed find that swapped onto the scene, 0.064 r).
  /// Measured at 0.04 / 0.05 / 0.06 / 0.07: 320x240 slip 98.987 / 99.001 / 99.004 / 99.002 % tracked, 0 swaps (without
  /// the edge test, 99.00 % and 1 swap; without the search 98.87 %); 640x480 97.59 / 97.60 / 97.60 / 97.61 % (97.42 %),
  /// 0 swaps. 0: off.
  float relaxed_edge_rms = 0.06f;
  /// Such a marker (not tracked in the last frame; its prediction is its neighbours' fit) is also taken with fewer
  /// agreeing rays, at least relaxed_near_rays of 24 with an RMS of at most relaxed_near_rms r, when the find lies
  /// within relaxed_near_fraction marker radii of the prediction (a marker under clutter on more than a third of its
  /// edge, where its neighbours put it; the blob that swapped with 13 rays, above, lay 11 px off). Acceptance (640x480
  /// | 320x240 slip: field RMSE, tracked, swaps): 0.259 px, 98.721 %, 0 | 0.162 px, 99.437 %, 0 without; 0.258
  /// px, 98.804 %, 0 | 0.162 px, 99.446 %, 0 with (docs/tracking.md, variants there). 0: off.
  float relaxed_near_fraction = 0.5f;
  int relaxed_near_rays = 12;
  float relaxed_near_rms = 0.03f;
  /// A track far off its neighbours' fit and not excused (it would be counted lost; verify_lost found nothing) is kept,
  /// in the field, when at least coherent_neighbours of its `neighbours` nearest were tracked in this frame with
  /// displacements within coherent_px (x width / 640) of its own and it correlates at trusted_ncc or better: a band of
  /// markers moving together under a rolling or pressed edge, which their neighbours' fit does not follow (a track on
  /// scene clutter moves alone). A track far off its fit with that support in the last frame needs one such neighbour
  /// (the band's ends, lost and not found again off the fit, would erode it one marker per frame). 0: off.
  int coherent_neighbours = 2;
  float coherent_px = 4.0f;
  /// Wide search for a lost marker: one untracked while its `neighbours` nearest are all tracked and have moved (at
  /// least adopt_still_px, median) is searched up to wide_fraction spacings from its neighbours' fit (a marker under
  /// a sharp tip moves 25 px while its neighbours one spacing away move 3-6 px: no fit of them predicts it, and the
  /// tracking's search, search_fraction around the fit, never reaches it), but no farther than the consistency check
  /// excuses (3 x its neighbours' own fit residuals: a marker departs from its neighbours' fit only where they depart
  /// from theirs; on a smoothly moving patch a blob that far off is the scene). A blob there that no tracked marker
  /// holds (half a spacing), correlating with the marker's disc at wide_ncc or better, and the only such blob in that
  /// disc, is followed; found wide_frames frames in a row, its offset from the fit changing by less than
  /// 0.1 spacings per frame, it takes the track over (MarkerCheck::Wide). 0: off.
  float wide_fraction = 0.75f;
  float wide_ncc = 0.93f;
  int wide_frames = 3;
  /// Reference repair: a marker whose reference position is off its marker's rest position (a spot of the scene
  /// taken for it while the reference was taken, or beside it then; an adoption beside one) shows a displacement its
  /// neighbours do not have for as long as the gel stands. Where at least 4 of its `neighbours` nearest are tracked, in
  /// the field, and within repair_still_px (x width / 640, median) of their references, a tracked marker that steps
  /// less than that per frame and departs from their median displacement by repair_px (x width / 640) or more (less
  /// than lost_fraction spacings) by the same offset (within repair_still_px) for repair_frames frames in a row, its
  /// blob a clean edge circle (20 of 24 rays, RMS at most 0.03 r), has its reference moved by the mean offset, if that
  /// brings it nearer its lattice site and within lattice_fraction spacings of it (a track that drifted onto a round
  /// scene spot beside its marker goes away from the site: without this test, 5 swapped marker-frames at 320x240;
  /// marker_set_version() increases, reference_version() does not). Measured (640x480 field RMSE, see
  /// docs/tracking.md): 0.280 -> 0.273 px; repair_px 0.6 / 0.75 / 1.0: 0.266 / 0.267 / 0.267 px with
  /// adopt_slide_fraction; repair_frames 2 / 3 / 5: 0.267 / 0.267 / 0.271. 0 frames: off.
  int repair_frames = 3;
  float repair_px = 1.0f;
  float repair_still_px = 0.25f;
  /// A hole's marker whose rest estimates on a still gel are not steady as a whole (the first ones pulled by clutter
  /// that then moved on) is adopted when its last adopt_fast_frames estimates are (within adopt_fast_px of their mean)
  /// and that mean lies within this fraction of the spacing of its lattice site, at that mean. Tighter than
  /// lattice_fraction: clutter standing beside a marker gives steady estimates too (320x240 slip: a blob 0.12 spacings
  /// off its site, adopted and swapped for 23 frames at 0.15). 640x480: 98.30 -> 98.35 % tracked, field 0.273 -> 0.267
  /// px. 0: off.
  float adopt_slide_fraction = 0.1f;
  /// A hole's marker on a still gel found adopt_near_frames frames in a row with its rest estimates within
  /// adopt_near_px of their mean is adopted then, before adopt_fast_frames, when that mean lies within
  /// adopt_near_fraction spacings of its lattice site (a blob of clutter beside a marker, steady too, lay 0.148
  /// spacings off its site at 320x240 slip, seed 50053: adopted after 4 frames without the site test, 23 swapped
  /// marker-frames). Acceptance (640x480 | 320x240 slip: field RMSE, tracked, swaps): 0.258 px, 98.839 %, 0 | 0.161
  /// px, 99.462 %, 0 without; 0.250 px, 99.108 %, 0 | 0.156 px, 99.572 %, 0 with (docs/tracking.md, variants there). 0
  /// frames: off.
  int adopt_near_frames = 3;
  float adopt_near_px = 0.35f;
  float adopt_near_fraction = 0.1f;
  /// No marker moves farther than this many spacings from its rest position: a gel's markers move about one spacing
  /// at most (real gels about 40 px at a 40-45 px spacing, docs/prior-art; the simulator saturates at 2.2 mm, 1.1
  /// spacings at 640x480). A track beyond it has left its marker: it is lost (out of the field), and a marker's
  /// estimate from its neighbours beyond it is replaced by the tracked markers' median displacement. Without it, a
  /// held-out rotational slip (marker_pen, pipe6.tds) let a block of tracks slide 170 px down the lattice onto other
  /// markers, moving together, kept: a field of 370 px; that episode's field RMSE 30.8 px, 204 swapped marker-frames
  /// without, 4.5 / 3.8 / 3.4 px and 15 / 7 / 2 with 2 / 1.5 / 1.25 spacings; the 70 acceptance episodes unchanged
  /// (docs/tracking.md). A lattice denser than the gel's reach needs a larger value. 0: off.
  float max_displacement_fraction = 1.5f;
};

struct TrackingStats {
  TrackingStatus status = TrackingStatus::NoReference;
  int tracked = 0;   // markers found in this frame
  int filled = 0;    // markers estimated from their neighbours
  int outliers = 0;  // tracked markers replaced by their neighbours' fit in the field
  int expected = 0;  // markers in the reference
  int reference_frames_left = 0;
  float median_step = 0.f;  // px, median motion of the found markers since the last frame
  std::string message;      // why, for BadInput / Covered / Jump / NoReference
};

/// What the last frame's checks made of one reference marker (diagnostics; see MarkerTracker::checks()).
enum class MarkerCheck : uint8_t {
  Tracked = 0,   // found and consistent with its neighbours' fit
  Filled = 1,    // not found (or dropped by the gate / one-to-one): estimated from its neighbours
  Replaced = 2,  // found, but replaced by its neighbours' fit in the field (consistency check)
  Lost = 3,      // found far off its neighbours' fit: counted lost, placed at the fit
  Refound = 4,   // found far off the fit, moved to a free marker found at the fit (verify_lost)
  Kept = 5,      // found far off the fit, kept as it is because it moves with the gel (verify_lost)
  Trusted = 6,   // found off the fit (not far), kept in the field for its disc correlation (trusted_ncc)
  Wide = 7,      // untracked, found by the wide search far off the fit and followed steadily: the track again
};
/// "tracked", "filled", "replaced", "lost", "refound", "kept", "trusted", "wide".
std::string_view check_name(MarkerCheck c);

struct MarkerCheckInfo {
  MarkerCheck check = MarkerCheck::Tracked;
  /// Distance of the tracked position from its neighbours' fit, px (0 when there was no fit or it was filled).
  float residual = 0.f;
  /// The spread that excuses a residual: the median of its neighbours' residuals (with the still-patch
  /// leave-out applied), px.
  float spread = 0.f;
};

class MarkerTracker {
 public:
  explicit MarkerTracker(TrackerOptions options = {}, DetectorOptions detector = {});

  /// Processes one frame (8-bit grey, or anything to_grey() accepts). Never throws for bad frames: an
  /// empty, wrongly typed or wrongly sized image (after a reference exists) gives status BadInput.
  TrackingStats update(const cv::Mat& image);
  /// Take a new reference over the next reference_frames frames (a different image size is then accepted).
  void request_reference();
  /// Use the given positions as the reference (for example known marker positions) for images of this
  /// size, without a reference phase. Throws InvalidInput for an empty list, non-finite positions or a
  /// bad size.
  void set_reference(std::span<const cv::Point2f> reference, cv::Size image);

  bool has_reference() const { return !reference_.empty(); }
  /// Increases every time a new reference is installed (fields before and after are not comparable).
  uint64_t reference_version() const { return reference_version_; }
  /// Increases when the reference markers change: a new reference or markers adopted into it (appended).
  uint64_t marker_set_version() const { return marker_set_version_; }
  cv::Size image_size() const { return image_size_; }
  std::span<const cv::Point2f> reference() const { return reference_; }
  /// Current positions (found or filled), one per reference marker.
  std::span<const cv::Point2f> positions() const { return positions_; }
  /// 1 if the marker was found in the last frame, 0 if filled.
  std::span<const uint8_t> tracked() const { return tracked_; }
  /// The positions the field is made from: positions() with inconsistent markers replaced (see
  /// TrackerOptions::outlier_px).
  std::span<const cv::Point2f> field_positions() const { return field_positions_; }
  /// Per reference marker, what the last frame's consistency check made of it (for diagnostics:
  /// tactile-sim describe --markers). Empty before the first tracked frame.
  std::span<const MarkerCheckInfo> checks() const { return checks_; }
  float spacing() const { return spacing_; }
  float marker_radius() const { return radius_; }
  const TrackingStats& last_stats() const { return stats_; }
  const TrackerOptions& options() const { return options_; }
  const MarkerDetector& detector() const { return detector_; }

 private:
  void collect_reference(const cv::Mat& grey);
  void finish_reference(const cv::Mat& grey);
  void install_reference(std::vector<cv::Point2f> ref, bool find_holes);
  void build_neighbours();
  void find_holes();
  void hole_neighbours();
  void add_neighbours(size_t first);
  void adopt(const cv::Mat& grey);
  struct Hole;
  bool adopt_moving(const cv::Mat& grey, Hole& hole);
  std::vector<Detection> complete_lattice(const cv::Mat& grey, const std::vector<cv::Point2f>& candidates) const;
  void track(const cv::Mat& grey);
  int track_pass(const cv::Mat& grey, std::span<const cv::Point2f> predicted, std::vector<cv::Point2f>& found,
                 std::vector<uint8_t>& ok, std::vector<float>& score, std::vector<uint8_t>& weak) const;
  void enforce_consistency(std::span<const cv::Point2f> predicted, std::vector<cv::Point2f>& found,
                           std::vector<uint8_t>& ok) const;
  void one_to_one(std::span<const cv::Point2f> predicted, const std::vector<cv::Point2f>& found,
                  std::vector<uint8_t>& ok) const;
  int grow(const cv::Mat& grey, std::vector<cv::Point2f>& predicted, std::vector<cv::Point2f>& found,
           std::vector<uint8_t>& ok, std::vector<float>& score) const;
  int from_neighbours(const cv::Mat& grey, std::vector<cv::Point2f>& found, std::vector<uint8_t>& ok,
                      std::vector<float>& score) const;
  bool vote_shift(const cv::Mat& grey, std::span<const cv::Point2f> predicted, cv::Point2f& shift) const;
  void fill(const std::vector<cv::Point2f>& found, const std::vector<uint8_t>& ok);
  int check_consistency(const cv::Mat& grey);
  // Each marker's edge radius measured when it joins the reference (kept_edge_radius), and the test against it.
  void measure_edge_radii(const cv::Mat& grey, size_t first);
  bool edge_mismatch(size_t i, const std::optional<Detection>& d) const;
  bool clean_edge(const Detection& d) const;  // 20 agreeing rays or more, RMS at most 0.03 r
  // max_displacement_fraction spacings (0: no bound).
  float displacement_bound() const { return options_.max_displacement_fraction * spacing_; }
  // Lattice sites one basis step from p, inside the image, with no reference marker or hole within 0.35 spacings.
  std::vector<cv::Point2f> free_sites_around(cv::Point2f p) const;
  // Where the reference lattice (its markers other than `skip`, the basis steps of find_holes) puts p's site; none when
  // too few markers are near.
  std::optional<cv::Point2f> site_of(cv::Point2f p, size_t skip) const;
  enum class Verdict : uint8_t { Lost, Refound, Kept };
  Verdict verify_lost(const cv::Mat& grey, size_t i, cv::Point2f fit, bool smooth);
  bool moves_with_gel(size_t i) const;
  bool surrounded(size_t i) const;
  void remember();
  bool slides_over_still_gel(size_t i) const;
  int search_wide(const cv::Mat& grey);
  void repair_references(const cv::Mat& grey);

  TrackerOptions options_;
  MarkerDetector detector_;
  bool auto_blur_ = true;  // DetectorOptions::blur_sigma <= 0: measured on each reference's markers
  TrackingStats stats_;
  cv::Size image_size_{};
  float radius_ = 0.f;
  float spacing_ = 0.f;
  uint64_t reference_version_ = 0;
  uint64_t marker_set_version_ = 0;
  // Reference phase.
  bool collecting_ = true;
  int collected_ = 0;
  std::vector<std::vector<cv::Point2f>> candidates_;  // per candidate, its position in each frame so far
  std::vector<float> candidate_contrast_;
  std::vector<int> candidate_misses_;
  // Tracking state.
  std::vector<cv::Point2f> reference_, positions_, previous_, field_positions_;
  std::vector<uint8_t> tracked_;
  std::vector<uint8_t> was_tracked_;  // tracked_ of the frame before: positions_ - previous_ is a measured step
  std::vector<MarkerCheckInfo> checks_;
  std::vector<uint8_t> weak_;  // found by the relaxed tests only, in the last frame (relaxed_tracking)
  // Each marker's edge radius (radial edges) when it joined the reference (or its reference was repaired); 0: not
  // measured, -1: its edge was not clean then.
  std::vector<float> edge_r_;
  std::vector<float> score_;  // disc correlation of each marker's detection in the last frame (0: not found)
  std::vector<std::vector<cv::Point2f>> history_;  // positions_ of the last drift_frames frames (a ring)
  size_t history_at_ = 0;                          // the oldest of them
  std::vector<int> run_;                           // frames in a row each marker was tracked
  int lost_ = 0;                                   // tracks dropped by the consistency check in the last frame
  std::vector<std::vector<int>> neighbours_;       // the `neighbours` nearest reference markers
  std::vector<std::vector<int>> wide_neighbours_;  // twice as many (local quadratic fits)
  // Lattice holes searched for markers to adopt (TrackerOptions::adopt_markers).
  struct Hole {
    cv::Point2f at;         // the lattice's position for it, px (reference frame)
    std::vector<int> nb;    // the nearest reference markers
    std::vector<int> wide;  // twice as many (the fit on a moving gel)
    cv::Point2f site;       // its lattice site (lattice_site of its reference neighbours; at if there is none)
    int misses = 0;         // still frames in a row not found
    cv::Point2f last{0, 0};
    // Its reference estimates (position - neighbours' displacement) in the frames in a row it was found steadily.
    std::vector<cv::Point2f> run;
    cv::Point2f rest() const;         // their mean
    std::vector<cv::Point2f> moving;  // the same on a moving gel (adopt_moving_frames), the last frames in a row
    cv::Point2f moving_last{0, 0};
    bool rough = false;  // in one of them its neighbours were off their fits (adopt_moving_residual_px)
  };
  std::vector<Hole> holes_;
  cv::Point2f basis_[2];  // the reference lattice's basis steps (find_holes)
  size_t frame_ = 0;      // adopt() calls, for searching long-missed holes every 4th frame
  // A blob the wide search follows for an untracked marker (TrackerOptions::wide_fraction).
  struct Lead {
    int hits = 0;              // frames in a row it was found (0: none followed)
    cv::Point2f at{0, 0};      // where, in the last of them
    cv::Point2f before{0, 0};  // where in the frame before (the track's velocity when it takes over)
    cv::Point2f offset{0, 0};  // at minus the neighbours' fit
    float score = 0.f;         // its disc correlation there
  };
  std::vector<Lead> leads_;
  std::vector<uint8_t> banded_;  // kept in the last frame for moving with its neighbours (coherent_neighbours)
  // Reference repair (TrackerOptions::repair_frames): per marker, frames in a row it stood off its still neighbours,
  // the offset in the first of them and the sum of the offsets.
  struct Repair {
    int frames = 0;
    cv::Point2f first{0, 0}, sum{0, 0};
  };
  std::vector<Repair> repair_;
};

}  // namespace tactile::tracking
