// The command line: exit codes, error messages, JSON output.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "perception/background.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;
using cg::test::run_command;

namespace {

std::string bin() {
  return cg::test::binary_path().string();
}
std::string src(const char* p) {
  return cg::test::source_path(p).string();
}

}  // namespace

TEST(Cli, HelpOnEverySubcommand) {
  for (const char* sub :
       {"check-config", "model", "echo", "serve", "feed", "run", "replay", "reset", "identify",
        "calibrate", "teach-background", "log", "security"}) {
    const auto r = run_command({bin(), sub, "--help"});
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << sub;
  }
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run_command({bin()}).exit_code, 2);
  EXPECT_EQ(run_command({bin(), "frobnicate"}).exit_code, 2);
  EXPECT_EQ(run_command({bin(), "serve"}).exit_code, 2);  // --config is required
  EXPECT_EQ(run_command({bin(), "serve", "--config", "/nonexistent.yaml"}).exit_code, 2);
  const auto echo = run_command({bin(), "echo", "/no/such/topic", "--timeout", "1"});
  EXPECT_EQ(echo.exit_code, 2);
  EXPECT_NE(echo.err.find("unknown topic /no/such/topic"), std::string::npos) << echo.err;
}

TEST(Cli, CheckConfigPrintsResolvedCell) {
  const auto r = run_command({bin(), "check-config", src("config/cells/default.yaml")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "cell");
  EXPECT_EQ(j["robot"]["model"]["name"], "ur5e");
  EXPECT_EQ(j["safety"]["body_regions"].size(), 12u);
  EXPECT_EQ(j["safety"]["body_regions"][0]["transient_force_n"], "not_permitted");
  EXPECT_EQ(j["safety"]["timeouts"]["joint_state_s"], 0.05);
  // The cameras' coverage of the monitored volume (issue 15): the default cell's two cameras
  // see less than half of its 5 x 5 x 2.5 m, and check-config says how much no camera sees.
  // 126 x 126 x 63 voxels of 0.04 m have their centres in the volume (its faces pass through
  // centres), less the table's 30 x 20 x 20.
  EXPECT_EQ(j["coverage"]["voxels"], 126 * 126 * 63 - 30 * 20 * 20);
  EXPECT_LT(j["coverage"]["seen_percent"].get<double>(), 50.0);
  EXPECT_NE(r.err.find("% of the monitored volume is in no camera's view (counted free"),
            std::string::npos)
      << r.err;
}

TEST(Cli, CheckConfigBadFileExitsTwoWithTheMessage) {
  const std::string text = cg::test::read_text(cg::test::source_path("config/robots/seed_pr.yaml"));
  std::string bad = text;
  const std::string from = "mass_kg: 3.0";
  bad.replace(bad.find(from), from.size(), "mass_kg: -3.0");
  const auto file = cg::test::write_temp("bad_seed.yaml", bad);
  const auto r = run_command({bin(), "check-config", file.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("configuration error: " + file.string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("joints[1].link.mass_kg: '-3.0': must be >= 0"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, ModelPrintsTheSeedClosedForm) {
  // seed Ex.1 with a1 = 0.30, link 2 length 0.60: p_2 = [a1 + 0.6 c2, 0, d1 - 0.6 s2].
  const double d1 = 0.7, th2 = 0.9;
  const auto r = run_command({bin(), "model", src("config/robots/seed_pr.yaml"), "--q", "0.7,0.9"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& T = j["T_base_flange"];
  ASSERT_EQ(T.size(), 4u);
  EXPECT_NEAR(T[0][3].get<double>(), 0.30 + 0.6 * std::cos(th2), 1e-12);
  EXPECT_NEAR(T[1][3].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(T[2][3].get<double>(), d1 - 0.6 * std::sin(th2), 1e-12);
  EXPECT_EQ(T[3], nlohmann::json::parse("[0.0, 0.0, 0.0, 1.0]"));
  ASSERT_EQ(j["link_frames"].size(), 2u);
  EXPECT_NEAR(j["link_frames"][0][2][3].get<double>(), d1, 1e-12);  // p_1 z = d1
}

TEST(Cli, ModelPrintsTheSeedDynamics) {
  // seed Ex.1 with m1 = 8, m2 = 3, l2 = 0.35, I2 = 0.12 (config/robots/seed_pr.yaml).
  const double m1 = 8, m2 = 3, l2 = 0.35, I2 = 0.12, g = 9.81;
  const double d1 = 0.5, th2 = 0.3, dd1 = 0.2, dth2 = -1.0, ddd1 = 0.7, ddth2 = -2.0;
  const auto r = run_command({bin(), "model", src("config/robots/seed_pr.yaml"), "--q", "0.5,0.3",
                              "--qd", "0.2,-1.0", "--qdd", "0.7,-2.0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double c2 = std::cos(th2), s2 = std::sin(th2);
  const double b11 = m1 + m2, b12 = -m2 * l2 * c2, b22 = I2 + m2 * l2 * l2;
  EXPECT_NEAR(j["inertia_matrix"][0][0].get<double>(), b11, 1e-12);
  EXPECT_NEAR(j["inertia_matrix"][0][1].get<double>(), b12, 1e-12);
  EXPECT_NEAR(j["inertia_matrix"][1][1].get<double>(), b22, 1e-12);
  EXPECT_NEAR(j["gravity_torques"][0].get<double>(), (m1 + m2) * g, 1e-12);
  EXPECT_NEAR(j["gravity_torques"][1].get<double>(), -m2 * g * l2 * c2, 1e-12);
  // C(q, qd) qd: d/dt(b12) = m2 l2 s2 dth2 acts on joint 1; nothing on joint 2.
  EXPECT_NEAR(j["coriolis_torques"][0].get<double>(), m2 * l2 * s2 * dth2 * dth2, 1e-12);
  EXPECT_NEAR(j["coriolis_torques"][1].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(j["torques"][0].get<double>(),
              b11 * ddd1 + b12 * ddth2 + m2 * l2 * s2 * dth2 * dth2 + (m1 + m2) * g, 1e-10);
  EXPECT_NEAR(j["torques"][1].get<double>(), b12 * ddd1 + b22 * ddth2 - m2 * g * l2 * c2, 1e-10);
  EXPECT_NEAR(j["kinetic_energy_J"].get<double>(),
              0.5 * (b11 * dd1 * dd1 + 2 * b12 * dd1 * dth2 + b22 * dth2 * dth2), 1e-12);
  EXPECT_NEAR(j["potential_energy_J"].get<double>(), m1 * g * d1 + m2 * g * (d1 - l2 * s2), 1e-12);
  // Flange Jacobian: joint 1 slides along z0; joint 2 turns about y0 at p_1 (length 0.6).
  const auto& J = j["jacobian_flange"];
  ASSERT_EQ(J.size(), 6u);
  EXPECT_NEAR(J[2][0].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(J[0][1].get<double>(), -0.6 * s2, 1e-12);
  EXPECT_NEAR(J[2][1].get<double>(), -0.6 * c2, 1e-12);
  EXPECT_NEAR(J[4][1].get<double>(), 1.0, 1e-12);
}

TEST(Cli, ModelRejectsWrongJointCountAndGarbage) {
  auto r = run_command({bin(), "model", src("config/robots/ur5e.yaml"), "--q", "0,0,0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("expected 6 joint values for ur5e, got 3"), std::string::npos) << r.err;
  r = run_command({bin(), "model", src("config/robots/ur5e.yaml"), "--q", "0,0,x,0,0,0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'x' is not a finite number"), std::string::npos) << r.err;
  r = run_command({bin(), "model", src("config/robots/ur5e.yaml"), "--q", "0,0,nan,0,0,0"});
  EXPECT_EQ(r.exit_code, 2);
  r = run_command(
      {bin(), "model", src("config/robots/ur5e.yaml"), "--q", "0,0,0,0,0,0", "--qd", "1,2"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--qd: expected 6 joint values for ur5e, got 2"), std::string::npos)
      << r.err;
}

TEST(Cli, EchoTimesOutWithExitOne) {
  const auto r = run_command({bin(), "echo", "/safety/speed_scaling", "--count", "1", "--timeout",
                              "0.5", "--domain", "43"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("0 sample(s) of /safety/speed_scaling within 0.5 s"), std::string::npos)
      << r.err;
}

// `run` draws a progress bar on a terminal and none when piped. The terminal is a real pseudo
// terminal from util-linux's `script` (Debian's essential bsdutils).
TEST(Cli, ProgressBarOnATerminalOnly) {
  const std::string scenario = src("scenarios/nan_joint.yaml");
  const auto piped = run_command({bin(), "run", scenario, "--domain", "137"});
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.err, "") << "a progress bar went into a pipe";
  const auto tty = run_command(
      {"/usr/bin/script", "-qec", bin() + " run " + scenario + " --domain 137", "/dev/null"});
  ASSERT_EQ(tty.exit_code, 0) << tty.out << tty.err;
  EXPECT_NE(tty.out.find("nan_joint ["), std::string::npos) << tty.out;
  EXPECT_NE(tty.out.find("] 100 %"), std::string::npos) << tty.out;
  EXPECT_NE(tty.out.find("PASS nan_joint"), std::string::npos) << tty.out;
}

// No source-tree path is compiled in: installed with `cmake --install` into a prefix outside
// the repository, the command finds the bundled demo and Cyclone XML under
// <prefix>/share/cobot-guard; pointed at a folder without them, it says so (exit 2).
TEST(Cli, InstalledCommandFindsItsBundledFiles) {
  const std::filesystem::path prefix =
      std::filesystem::path(::testing::TempDir()) / "cobot_guard_prefix";
  std::filesystem::remove_all(prefix);
  const auto install = run_command(
      {COBOT_GUARD_CMAKE, "--install", COBOT_GUARD_BUILD_DIR, "--prefix", prefix.string()});
  ASSERT_EQ(install.exit_code, 0) << install.out << install.err;
  const std::string installed = (prefix / "bin" / "cobot-guard").string();
  ASSERT_TRUE(std::filesystem::exists(prefix / "share/cobot-guard/scenarios/demo.yaml"));
  const auto r = run_command({installed, "run", "--json", "--domain", "148"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["scenario"], "demo");
  EXPECT_EQ(j["file"].get<std::string>().rfind((prefix / "share/cobot-guard").string(), 0), 0u)
      << j["file"];
  const auto none =
      run_command({"/usr/bin/env", "COBOT_GUARD_DATA_DIR=/nonexistent", installed, "run"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("bundled scenarios/demo.yaml was not found"), std::string::npos)
      << none.err;
  // The systemd unit, its ExecStart at this prefix; systemd's own checker accepts an instance
  // of it (a template itself cannot be verified).
  const std::filesystem::path unit = prefix / "lib/systemd/system/cobot-guard@.service";
  ASSERT_TRUE(std::filesystem::exists(unit));
  const std::string text = cg::test::read_text(unit);
  EXPECT_NE(text.find("Type=notify\n"), std::string::npos);
  EXPECT_NE(text.find("WatchdogSec=1s\n"), std::string::npos);
  // The audit log is what holds a restarted monitor until a reset: it must be there.
  EXPECT_NE(text.find("ExecStart=" + installed +
                      " serve --config /etc/cobot-guard/%i.yaml --audit-log "
                      "/var/log/cobot-guard/%i.audit.jsonl\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("RestartPreventExitStatus=2\n"), std::string::npos);
  const std::filesystem::path instance = prefix / "cobot-guard@default.service";
  std::filesystem::copy_file(unit, instance);
  const auto verify = run_command({"/usr/bin/systemd-analyze", "verify", instance.string()});
  EXPECT_EQ(verify.exit_code, 0) << verify.out << verify.err;
  EXPECT_EQ(verify.err.find(instance.filename().string()), std::string::npos)
      << "a complaint about the unit: " << verify.err;
  std::filesystem::remove_all(prefix);
}

// `security init` (issue 16): two authorities, each role's certificate from the identity CA
// only, its permissions (and the governance) signed by the permissions CA only, keys for the
// owner alone; checked with openssl's own verification, not the command's.
TEST(Cli, SecurityInitMakesTwoAuthoritiesAndSignedDocuments) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "keystore";
  std::filesystem::remove_all(dir);
  const std::string cell = cg::test::source_path("config/cells/default.yaml").string();
  const auto r =
      run_command({bin(), "security", "init", dir.string(), "--config", cell, "--simulation"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::filesystem::path pub = dir / "public", priv = dir / "private";
  const std::string id_ca = (pub / "identity_ca.cert.pem").string();
  const std::string perm_ca = (pub / "permissions_ca.cert.pem").string();
  const auto mode = [](const std::filesystem::path& p) {
    return static_cast<unsigned>(std::filesystem::status(p).permissions()) & 0777u;
  };
  EXPECT_EQ(mode(priv), 0700u);
  EXPECT_EQ(mode(priv / "identity_ca.key.pem") & 077u, 0u);
  EXPECT_EQ(mode(priv / "permissions_ca.key.pem") & 077u, 0u);
  const auto enclave = [&](const std::string& role) { return dir / "enclaves/cobot_guard" / role; };
  // The default cell's cameras are 'overhead' and 'opposite'.
  for (const char* role :
       {"monitor", "robot_driver", "camera_overhead", "camera_opposite", "ft_sensor",
        "enabling_device", "operator", "observer", "commissioning", "simulated_cell"}) {
    const std::filesystem::path e = enclave(role);
    SCOPED_TRACE(role);
    for (const char* f : {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem",
                          "governance.p7s", "permissions.xml", "permissions.p7s"})
      ASSERT_TRUE(std::filesystem::exists(e / f)) << f;
    EXPECT_EQ(mode(e / "key.pem") & 077u, 0u);
    const std::string cert = (e / "cert.pem").string();
    EXPECT_EQ(run_command({"/usr/bin/openssl", "verify", "-CAfile", id_ca, cert}).exit_code, 0);
    EXPECT_NE(run_command({"/usr/bin/openssl", "verify", "-CAfile", perm_ca, cert}).exit_code, 0)
        << "the permissions CA must not vouch for identities";
    const std::string p7s = (e / "permissions.p7s").string();
    const auto ok = run_command(
        {"/usr/bin/openssl", "smime", "-verify", "-in", p7s, "-CAfile", perm_ca, "-text"});
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
    std::string signed_text = ok.out;  // S/MIME's text mode signs the CRLF form
    std::erase(signed_text, '\r');
    EXPECT_EQ(signed_text, cg::test::read_text(e / "permissions.xml"));
    EXPECT_NE(
        run_command({"/usr/bin/openssl", "smime", "-verify", "-in", p7s, "-CAfile", id_ca, "-text"})
            .exit_code,
        0)
        << "the identity CA must not vouch for permissions";
    // The certificate's subject is the grant's subject_name (RFC 2253 prints it last first).
    const auto subj = run_command(
        {"/usr/bin/openssl", "x509", "-in", cert, "-noout", "-subject", "-nameopt", "RFC2253"});
    EXPECT_EQ(subj.out, std::string("subject=OU=cell default,O=cobot-guard,CN=") + role + "\n");
    EXPECT_NE(ok.out.find(std::string("<subject_name>CN=") + role +
                          ",O=cobot-guard,OU=cell default</subject_name>"),
              std::string::npos);
  }
  EXPECT_EQ(run_command({"/usr/bin/openssl", "smime", "-verify", "-in",
                         (dir / "enclaves/governance.p7s").string(), "-CAfile", perm_ca, "-text"})
                .exit_code,
            0);
  // Only the operator (and the simulated cell) may reset; the observer publishes nothing.
  const std::string op = cg::test::read_text(enclave("operator") / "permissions.xml");
  const std::string mon = cg::test::read_text(enclave("monitor") / "permissions.xml");
  const std::string obs = cg::test::read_text(enclave("observer") / "permissions.xml");
  const auto publishes = [](const std::string& xml, const std::string& topic) {
    const std::size_t a = xml.find("<publish>"), b = xml.find("</publish>");
    return a != std::string::npos &&
           xml.substr(a, b - a).find("<topic>" + topic + "</topic>") != std::string::npos;
  };
  EXPECT_TRUE(publishes(op, "rt/safety/reset"));
  EXPECT_FALSE(publishes(mon, "rt/safety/reset"));
  EXPECT_TRUE(publishes(mon, "rt/safety/speed_scaling"));
  EXPECT_FALSE(publishes(op, "rt/safety/speed_scaling"));
  EXPECT_EQ(obs.find("<publish>"), std::string::npos);
  // A keystore is never overwritten.
  const auto again = run_command({bin(), "security", "init", dir.string(), "--config", cell});
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("never overwritten"), std::string::npos) << again.err;
  std::filesystem::remove_all(dir);
  // Without openssl: said so, exit 1, and nothing half made left behind.
  const auto none = run_command({"/usr/bin/env", "PATH=/nonexistent", bin(), "security", "init",
                                 dir.string(), "--config", cell});
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("cannot run openssl"), std::string::npos) << none.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

// `teach-background` end to end over DDS: `feed --walk` publishes the default cell's two
// cameras (a person walking through); 30 frames of the overhead camera are taught, written as
// a PCD file, and a cell naming it loads. Its ranges are the cell's floor and table within
// 3 noise sigmas at 95 % of the pixels (the person and noise take the rest). A cell that names
// a file of another resolution, or one taught with the camera elsewhere (every range 10 %
// longer: higher up than the cell says), is refused with the file named; a sensor the cell
// lacks is a usage error.
TEST(Cli, TeachBackgroundWritesAFileTheCellLoads) {
  const std::string cell = src("config/cells/default.yaml");
  const std::string out =
      (cg::test::write_temp("t/keep", "").parent_path() / "overhead.pcd").string();
  {
    cg::test::ChildProcess feed(
        {bin(), "feed", "--config", cell, "--domain", "45", "--walk", "--duration", "20"});
    const auto r = run_command({bin(), "teach-background", "--config", cell, "--domain", "45",
                                "--sensor", "overhead", "--output", out, "--timeout", "15"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["frames"], 30);
    EXPECT_EQ(j["farther_than_the_cell"], 0);
    EXPECT_NE(r.err.find("taught: "), std::string::npos) << r.err;
  }
  const cg::CellConfig c = cg::load_cell(cell);
  const cg::BackgroundModel computed = cg::sensor_background(c, 0);
  const std::vector<float> taught = cg::read_background_pcd(out, 160, 120);
  std::size_t close = 0;
  for (std::size_t i = 0; i < taught.size(); ++i)
    close += std::abs(taught[i] - computed.range_m[i]) <= 3.0 * c.sensors[0].range_noise_m;
  EXPECT_GE(close, computed.expected * 95 / 100);
  const auto with_taught = [&](const std::string& name, const std::string& file) {
    return cg::test::edited_cell(
        "default.yaml", name,
        {{"background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}  # docs/architecture.md\n"
          "  - name: opposite",
          "background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05, taught: " + file +
              "}\n  - name: opposite"}});
  };
  const auto ok = run_command({bin(), "check-config", with_taught("taught_ok", out).string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  // Another resolution.
  const std::string small = (std::filesystem::path(out).parent_path() / "small.pcd").string();
  cg::write_background_pcd(small, 2, 2, std::vector<float>(4, 1.0f),
                           std::vector<Eigen::Vector3f>(4, Eigen::Vector3f::UnitZ()));
  const auto bad_size =
      run_command({bin(), "check-config", with_taught("taught_small", small).string()});
  EXPECT_EQ(bad_size.exit_code, 2);
  EXPECT_NE(bad_size.err.find("background.taught"), std::string::npos) << bad_size.err;
  EXPECT_NE(bad_size.err.find("small.pcd:7: WIDTH is '2', expected '160'"), std::string::npos)
      << bad_size.err;
  // Taught higher up than the cell puts the camera: its floor farther everywhere.
  std::vector<float> farther = computed.range_m;
  for (float& r : farther)
    r *= 1.1f;
  const std::string wrong = (std::filesystem::path(out).parent_path() / "wrong.pcd").string();
  cg::write_background_pcd(wrong, 160, 120, farther, computed.ray_S);
  const auto elsewhere =
      run_command({bin(), "check-config", with_taught("taught_wrong", wrong).string()});
  EXPECT_EQ(elsewhere.exit_code, 2);
  EXPECT_NE(elsewhere.err.find("sensor 'overhead': its taught background"), std::string::npos)
      << elsewhere.err;
  // A file of a covered view: every range 0.31 m (just beyond range_min), refused at load.
  const std::string covered = (std::filesystem::path(out).parent_path() / "covered.pcd").string();
  cg::write_background_pcd(covered, 160, 120, std::vector<float>(computed.range_m.size(), 0.31f),
                           computed.ray_S);
  const auto cover =
      run_command({bin(), "check-config", with_taught("taught_covered", covered).string()});
  EXPECT_EQ(cover.exit_code, 2);
  EXPECT_NE(cover.err.find("nearer of the"), std::string::npos) << cover.err;
  const auto missing = run_command({bin(), "teach-background", "--config", cell, "--sensor", "side",
                                    "--output", out, "--timeout", "1"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no sensor 'side'"), std::string::npos) << missing.err;
}
