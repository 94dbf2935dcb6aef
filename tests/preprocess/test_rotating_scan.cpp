// CObservationRotatingScan (MRPT 2.x's organised lidar scan) as an input: range image -> points
// with the model's elevations and a per-point time from the column (the same against decoded
// Velodyne packets: tests/simulation/test_rotating_from_velodyne.cpp).
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationRotatingScan.h>
#include <mrpt/obs/VelodyneCalibration.h>

#include <cmath>

namespace
{
/// A VLP-16 sweep of `cols` firings laid out as MRPT 2.5.8's fromVelodyne() does: the image is
/// 16 x (16 * cols) with firings in the first `cols` columns and Velodyne's clockwise azimuth.
/// Every firing returns; row r, column c at (10 + r * 0.1 + c * 0.001) m.
mrpt::obs::CObservationRotatingScan vlp16(std::size_t cols)
{
    mrpt::obs::CObservationRotatingScan o;
    o.rowCount = 16;
    o.columnCount = static_cast<uint16_t>(16 * cols);
    o.lidarModel = "VLP-16";
    o.rangeResolution = 0.002;
    o.startAzimuth = 0.5;
    o.azimuthSpan = 2 * M_PI;
    o.sweepDuration = 0.1;
    o.rangeImage.setZero(16, int(16 * cols));
    o.intensityImage.setZero(16, int(16 * cols));
    for (int r = 0; r < 16; r++)
        for (int c = 0; c < int(cols); c++)
        {
            o.rangeImage(r, c) = uint16_t(std::lround((10 + r * 0.1 + c * 0.001) / 0.002));
            o.intensityImage(r, c) = uint8_t(r * 10);
        }
    o.rangeImage(3, 7) = 0;  // no return
    return o;
}
}  // namespace

TEST(RotatingScan, Vlp16RangeImageBecomesPointsWithElevationsAndTimes)
{
    const auto o = vlp16(360);
    ASSERT_TRUE(locus::ObservationProcessor::carriesPoints(o));
    locus::PointCloud p;
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(o, p));
    ASSERT_EQ(p.size(), 16u * 360u - 1u);
    ASSERT_TRUE(p.hasTime());
    ASSERT_TRUE(p.hasIntensity());
    const double elev[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
    std::size_t i = 0;
    for (int c = 0; c < 360; c++)
        for (int r = 0; r < 16; r++)
        {
            if (r == 3 && c == 7) continue;
            const double d = std::lround((10 + r * 0.1 + c * 0.001) / 0.002) * 0.002;
            const double az = 0.5 + 2 * M_PI * c / 360.0, el = elev[r] * M_PI / 180;
            EXPECT_NEAR(p.x[i], d * std::cos(el) * std::cos(az), 1e-4) << r << " " << c;
            EXPECT_NEAR(p.y[i], -d * std::cos(el) * std::sin(az), 1e-4) << r << " " << c;
            EXPECT_NEAR(p.z[i], d * std::sin(el), 1e-4) << r << " " << c;
            EXPECT_NEAR(p.time[i], 0.1 * c / 360.0, 1e-7);
            EXPECT_EQ(p.intensity[i], float(r * 10));
            i++;
        }
}

TEST(RotatingScan, SingleRowScanMatchesMrptsOwnConversionOfA2DScan)
{
    mrpt::obs::CObservation2DRangeScan s;
    s.aperture = float(M_PI);
    s.rightToLeft = true;
    s.maxRange = 80;
    s.resizeScan(181);
    for (std::size_t k = 0; k < 181; k++)
    {
        s.setScanRange(k, float(5 + 0.01 * k));
        s.setScanRangeValidity(k, true);
    }
    mrpt::obs::CObservationRotatingScan o;
    o.fromScan2D(s);  // MRPT's converter: 1 row, azimuth start + i * aperture / N
    locus::PointCloud fromRot, from2d;
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(o, fromRot));
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(s, from2d));
    ASSERT_EQ(fromRot.size(), 181u);
    ASSERT_EQ(from2d.size(), 181u);
    for (std::size_t k = 0; k < 181; k++)
    {
        EXPECT_NEAR(fromRot.point(k).norm(), from2d.point(k).norm(), 0.006);  // 1 cm units
        EXPECT_EQ(fromRot.z[k], 0.0f);
        // The 2D scan spaces rays aperture / (N - 1) apart, MRPT's converter aperture / N: the
        // same ray directions to within k * (pi/180 - pi/181).
        const double a1 = std::atan2(fromRot.y[k], fromRot.x[k]);
        const double a2 = std::atan2(from2d.y[k], from2d.x[k]);
        EXPECT_NEAR(a1, a2, k * (M_PI / 180 - M_PI / 181) + 1e-5) << k;
    }
}

TEST(RotatingScan, UnknownMultiRowModelIsANamedError)
{
    auto o = vlp16(10);
    o.lidarModel = "OS1-64-mystery";
    locus::PointCloud p;
    try
    {
        locus::ObservationProcessor::extractSensorPoints(o, p);
        FAIL() << "accepted a model without elevations";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("lidarModel 'OS1-64-mystery' with 16 rows"),
                  std::string::npos)
            << e.what();
    }
    o = vlp16(10);
    o.columnCount = 161;  // inconsistent with the image
    EXPECT_THROW(locus::ObservationProcessor::extractSensorPoints(o, p), locus::Error);
}

TEST(RotatingScan, RowElevationsAreMrptsDefaultVelodyneCalibrations)
{
    // (model name in the observation, in MRPT's calibration table, rows)
    for (const auto& [model, calibName, rows] :
         {std::tuple<std::string, std::string, int>{"VLP-16", "VLP16", 16},
          {"HDL-32E", "HDL32", 32}})
    {
        const auto& calib = mrpt::obs::VelodyneCalibration::LoadDefaultCalibration(calibName);
        ASSERT_EQ(calib.laser_corrections.size(), std::size_t(rows)) << model;
        mrpt::obs::CObservationRotatingScan o;
        o.rowCount = uint16_t(rows);
        o.columnCount = uint16_t(rows);  // one firing (fromVelodyne's layout)
        o.lidarModel = model;
        o.rangeResolution = 0.002;
        o.rangeImage.setZero(rows, rows);
        for (int r = 0; r < rows; r++) o.rangeImage(r, 0) = 5000;  // 10 m
        locus::PointCloud p;
        ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(o, p));
        ASSERT_EQ(p.size(), std::size_t(rows));
        for (int r = 0; r < rows; r++)
            EXPECT_NEAR(std::asin(p.z[r] / 10.0) * 180 / M_PI,
                        calib.laser_corrections[std::size_t(r)].verticalCorrection, 0.01)
                << model << " laser " << r;
    }
}
