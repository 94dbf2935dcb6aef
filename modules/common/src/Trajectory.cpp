#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <mrpt/poses/CPose3D.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace locus
{
Trajectory readTum(const std::string& path)
{
    std::ifstream f(path);
    if (!f) throw Error(path + ": cannot open trajectory file");
    Trajectory out;
    std::string line;
    int lineNo = 0;
    while (std::getline(f, line))
    {
        lineNo++;
        const auto b = line.find_first_not_of(" \t\r");
        if (b == std::string::npos || line[b] == '#') continue;
        std::istringstream ss(line);
        double v[8];
        for (int i = 0; i < 8; i++)
            if (!(ss >> v[i]))
                throw Error(path + ":" + std::to_string(lineNo) +
                            ": expected 8 numbers 't tx ty tz qx qy qz qw'");
        std::string extra;
        if (ss >> extra)
            throw Error(path + ":" + std::to_string(lineNo) + ": more than 8 values on the line");
        for (double x : v)
            if (!std::isfinite(x))
                throw Error(path + ":" + std::to_string(lineNo) + ": non-finite value");
        Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
        if (std::abs(q.norm() - 1.0) > 1e-3)
            throw Error(path + ":" + std::to_string(lineNo) + ": quaternion is not unit (norm " +
                        std::to_string(q.norm()) + ")");
        StampedPose p;
        p.t = v[0];
        p.T.setIdentity();
        p.T.linear() = q.normalized().toRotationMatrix();
        p.T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
        out.push_back(p);
    }
    return out;
}

std::string tumLine(const StampedPose& p)
{
    const Eigen::Quaterniond q(p.T.linear());
    const Eigen::Vector3d t = p.T.translation();
    char buf[256];
    std::snprintf(buf, sizeof(buf), "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f", p.t, t.x(), t.y(),
                  t.z(), q.x(), q.y(), q.z(), q.w());
    return buf;
}

void writeTum(const std::string& path, const Trajectory& traj)
{
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp);
        if (!f) throw Error(path + ": cannot write trajectory file");
        f << "# t tx ty tz qx qy qz qw\n";
        for (const auto& p : traj) f << tumLine(p) << "\n";
        if (!f) throw Error(path + ": write failed (disk full?)");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw Error(path + ": cannot rename temporary file: " + std::strerror(errno));
}

TumWriter::TumWriter(const std::string& path) : path_(path)
{
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
    std::fputs("# t tx ty tz qx qy qz qw\n", f_);
    std::fflush(f_);
}

TumWriter::~TumWriter()
{
    if (f_) std::fclose(f_);
}

void TumWriter::write(const StampedPose& p)
{
    const std::string l = tumLine(p) + "\n";
    const long good = std::ftell(f_);
    if (std::fputs(l.c_str(), f_) < 0 || std::fflush(f_) != 0)
    {
        const int err = errno;
        // Disk full: cut the partial line so the file stays parseable up to the last pose.
        if (good >= 0 && ftruncate(fileno(f_), good) == 0) std::fseek(f_, good, SEEK_SET);
        throw Error(path_ + ": write failed: " + std::strerror(err));
    }
}

Eigen::Isometry3d toIsometry(const mrpt::poses::CPose3D& p)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const auto R = p.getRotationMatrix();
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) T.linear()(r, c) = R(r, c);
    T.translation() = Eigen::Vector3d(p.x(), p.y(), p.z());
    return T;
}

mrpt::poses::CPose3D toCPose3D(const Eigen::Isometry3d& T)
{
    mrpt::math::CMatrixDouble44 M;
    const Eigen::Matrix4d m = T.matrix();
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) M(r, c) = m(r, c);
    return mrpt::poses::CPose3D(M);
}

}  // namespace locus
