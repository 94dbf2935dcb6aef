#pragma once
// The VLP-16 firing pattern and data-packet layout, exactly as MRPT 2.5.8 decodes them.
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/obs/VelodyneCalibration.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace locus::simulation
{
/// A 10 Hz sweep is 1800 firings (0.2 deg apart) of 16 lasers (-15..+15 deg, 2 deg apart), sent
/// in 150 data packets of 12 blocks. Packet layout (1206 bytes, little-endian): each block is a
/// 0xEEFF header, the block azimuth in hundredths of degree, then 32 returns of (distance in
/// 2 mm units, intensity). MRPT 2.5.8 decodes only the first 16 returns of a block (one firing),
/// so every block carries ONE firing in returns 0..15 and leaves returns 16..31 empty (distance
/// 0 = no return): a valid VLP-16 packet, 0.2 deg azimuth resolution as decoded by MRPT. The
/// sweep starts at azimuth 0 (sensor +x) and turns clockwise seen from above, like the sensor.
///
/// Ray geometry: instead of re-deriving MRPT's conventions (its per-laser azimuth interpolation,
/// its 36000-entry sine table, the calibration's offsets), the table of ray origins and
/// directions in the sensor frame is obtained once by decoding a template sweep with MRPT's own
/// generatePointCloud() at two distances. A simulated return cast along ray (f, l) therefore
/// decodes to the simulated point up to the 2 mm range quantisation.
///
/// Time: MRPT stamps every point of a packet with the packet time (observation timestamp + the
/// packet's GPS microseconds minus the first packet's, truncated to whole microseconds after a
/// round trip through seconds as a double, so 2667 us comes back as 2666). The simulator writes
/// the nominal offsets (1/150 s = 666.7 us apart, rounded to whole us) and casts all firings of
/// a packet from the sensor pose at the time MRPT will decode, so the decoded per-point time is
/// exactly the time the point was generated at.
class Vlp16
{
   public:
    static constexpr int kLasers = 16;
    static constexpr int kFiringsPerPacket = 12;
    static constexpr int kPacketsPerSweep = 150;
    static constexpr int kFiringsPerSweep = kFiringsPerPacket * kPacketsPerSweep;  // 1800
    static constexpr int kRotationStep = 20;              ///< hundredths of degree per firing
    static constexpr std::int64_t kSweepUs = 100000;      ///< 10 Hz
    static constexpr double kDistanceResolution = 0.002;  ///< m per distance unit

    /// The shared, lazily built geometry (thread-safe).
    static const Vlp16& instance();

    /// The GPS offset written in packet p (us after the first packet): round(p * 1e5 / 150).
    static std::int64_t nominalPacketOffsetUs(int p)
    {
        return (static_cast<std::int64_t>(p) * kSweepUs * 2 + kPacketsPerSweep) /
               (2 * kPacketsPerSweep);
    }
    /// The packet time MRPT 2.5.8 decodes from a GPS offset of g us: timestampAdd(t, g * 1e-6)
    /// truncates g * 1e-6 * 1e6 to whole microseconds, so some values come back 1 us short
    /// (2667 -> 2666.9999999999995 -> 2666).
    static std::int64_t decodedOffsetUs(std::int64_t g)
    {
        const double seconds = static_cast<double>(static_cast<std::uint32_t>(g)) * 1e-6;
        return static_cast<std::int64_t>(seconds * 1e6);
    }
    /// Time of packet p after the sweep start, as MRPT decodes it (at most 1 us before the
    /// nominal one): the simulator casts the packet's firings at this time.
    static std::int64_t packetOffsetUs(int p) { return decodedOffsetUs(nominalPacketOffsetUs(p)); }
    /// Ray of laser l in firing f of a sweep, in the sensor frame (unit direction).
    const Eigen::Vector3d& origin(int f, int l) const { return origin_[f * kLasers + l]; }
    const Eigen::Vector3d& direction(int f, int l) const { return dir_[f * kLasers + l]; }
    /// True when every ray starts at the sensor origin (the default VLP16 calibration).
    bool raysShareOrigin() const { return shareOrigin_; }
    /// Ring of laser l: 0 = lowest beam (-15 deg) .. 15 = highest (+15 deg).
    int ring(int l) const { return ring_[l]; }
    const mrpt::obs::VelodyneCalibration& calibration() const { return calibration_; }

    /// Fills packet p of a sweep: block b = firing 12 p + b, distances in 2 mm units (0 = no
    /// return) and intensities for its 16 lasers, GPS time in microseconds past the hour.
    static void encodePacket(int p, const std::uint16_t* distance, const std::uint8_t* intensity,
                             std::uint32_t gpsMicroseconds,
                             mrpt::obs::CObservationVelodyneScan::TVelodyneRawPacket& out);

   private:
    Vlp16();
    mrpt::obs::VelodyneCalibration calibration_;
    std::vector<Eigen::Vector3d> origin_, dir_;
    std::array<int, kLasers> ring_{};
    bool shareOrigin_ = true;
};

}  // namespace locus::simulation
