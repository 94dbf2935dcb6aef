#include <locus/common/Error.h>
#include <locus/simulation/Vlp16.h>

#include <algorithm>
#include <cstring>
#include <numeric>

namespace locus::simulation
{
using Velo = mrpt::obs::CObservationVelodyneScan;
static_assert(sizeof(Velo::TVelodyneRawPacket) == 1206, "VLP-16 data packet is 1206 bytes");

void Vlp16::encodePacket(int p, const std::uint16_t* distance, const std::uint8_t* intensity,
                         std::uint32_t gpsMicroseconds, Velo::TVelodyneRawPacket& out)
{
    unsigned char raw[1206] = {};
    for (int b = 0; b < kFiringsPerPacket; b++)
    {
        unsigned char* blk = raw + 100 * b;
        blk[0] = 0xFF;  // 0xEEFF, little-endian: upper bank
        blk[1] = 0xEE;
        const int f = p * kFiringsPerPacket + b;
        const std::uint16_t rot = static_cast<std::uint16_t>((f * kRotationStep) % 36000);
        blk[2] = static_cast<unsigned char>(rot & 0xFF);
        blk[3] = static_cast<unsigned char>(rot >> 8);
        for (int l = 0; l < kLasers; l++)
        {
            const std::uint16_t d = distance[b * kLasers + l];
            blk[4 + 3 * l] = static_cast<unsigned char>(d & 0xFF);
            blk[5 + 3 * l] = static_cast<unsigned char>(d >> 8);
            blk[6 + 3 * l] = intensity[b * kLasers + l];
        }
    }
    for (int i = 0; i < 4; i++)
        raw[1200 + i] = static_cast<unsigned char>(gpsMicroseconds >> (8 * i));
    raw[1204] = Velo::RETMODE_STRONGEST;
    raw[1205] = 0x22;  // VLP-16
    std::memcpy(&out, raw, sizeof raw);
}

const Vlp16& Vlp16::instance()
{
    static const Vlp16 g;
    return g;
}

Vlp16::Vlp16()
{
    calibration_ = mrpt::obs::VelodyneCalibration::LoadDefaultCalibration("VLP16");
    if (calibration_.laser_corrections.size() != kLasers)
        throw Error("MRPT's default VLP16 calibration does not have 16 lasers");
    // Decode a template sweep at two ranges with MRPT's decoder.
    constexpr std::uint16_t kD1 = 5000, kD2 = 25000;  // 10 m and 50 m
    std::vector<Eigen::Vector3d> pts[2];
    for (int pass = 0; pass < 2; pass++)
    {
        Velo v;
        v.calibration = calibration_;
        v.minRange = 0.1;
        v.maxRange = 200;
        v.timestamp = mrpt::Clock::fromDouble(1000.0);
        std::vector<std::uint16_t> dist(kFiringsPerPacket * kLasers, pass == 0 ? kD1 : kD2);
        std::vector<std::uint8_t> inten(kFiringsPerPacket * kLasers, 100);
        v.scan_packets.resize(kPacketsPerSweep);
        for (int p = 0; p < kPacketsPerSweep; p++)
            encodePacket(p, dist.data(), inten.data(),
                         static_cast<std::uint32_t>(packetOffsetUs(p)), v.scan_packets[p]);
        Velo::TGeneratePointCloudParameters gp;
        gp.minDistance = 0.0f;
        gp.generatePerPointTimestamp = false;
        v.generatePointCloud(gp);
        const auto& pc = v.point_cloud;
        if (pc.size() != static_cast<std::size_t>(kFiringsPerSweep * kLasers))
            throw Error("MRPT decoded " + std::to_string(pc.size()) +
                        " points from the VLP-16 "
                        "template sweep, expected " +
                        std::to_string(kFiringsPerSweep * kLasers));
        for (std::size_t i = 0; i < pc.size(); i++)
        {
            if (pc.laser_id[i] != static_cast<int>(i % kLasers))
                throw Error("MRPT's VLP-16 decoding order is not block by block, laser by laser");
            pts[pass].emplace_back(pc.x[i], pc.y[i], pc.z[i]);
        }
    }
    const double d1 = kD1 * kDistanceResolution, d2 = kD2 * kDistanceResolution;
    origin_.resize(pts[0].size());
    dir_.resize(pts[0].size());
    for (std::size_t i = 0; i < pts[0].size(); i++)
    {
        dir_[i] = ((pts[1][i] - pts[0][i]) / (d2 - d1)).normalized();
        origin_[i] = pts[0][i] - d1 * dir_[i];
        // float decoding leaves ~1e-6 m of noise in a zero offset
        if (origin_[i].norm() < 1e-4)
            origin_[i].setZero();
        else
            shareOrigin_ = false;
    }
    std::array<int, kLasers> order;
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b)
              {
                  return calibration_.laser_corrections[a].verticalCorrection <
                         calibration_.laser_corrections[b].verticalCorrection;
              });
    for (int r = 0; r < kLasers; r++) ring_[order[r]] = r;
}

}  // namespace locus::simulation
