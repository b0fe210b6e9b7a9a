// The container image, the Compose file and the Kubernetes manifests agree
// with each other and with the server: the port the settings listen on is
// the one exposed, probed and served; the settings are mounted where the
// server is told to read them; shutdown fits the grace periods; the image
// runs as the user the manifests expect, under the project's version; the
// shipped missions load, with settings the server accepts. Where kubectl is
// installed, what kustomize builds from the manifests says so too.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

#include <unistd.h>

#include "integration/child_process.h"
#include "mission/mission_spec.h"
#include "service/planner_server.h"
#include "service/server_config.h"
#include "service/session_config.h"

namespace ipp::service {
namespace {

const std::filesystem::path kSource = IPP_SOURCE_DIR;

std::string text_of(const std::filesystem::path& relative) {
  std::ifstream in(kSource / relative);
  if (!in) throw std::runtime_error("cannot read " + relative.string());
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

YAML::Node yaml_of(const std::filesystem::path& relative) {
  return YAML::Load(text_of(relative));
}

// The first capture of `pattern` in the Dockerfile.
std::string from_dockerfile(const std::string& pattern) {
  std::smatch match;
  const std::string text = text_of("docker/Dockerfile");
  if (!std::regex_search(text, match, std::regex(pattern))) {
    throw std::runtime_error("docker/Dockerfile has no match for " + pattern);
  }
  return match[1];
}

// The value following `flag` in a command line.
std::string argument_after(const YAML::Node& command, const std::string& flag) {
  for (std::size_t i = 0; i + 1 < command.size(); ++i) {
    if (command[i].as<std::string>() == flag) return command[i + 1].as<std::string>();
  }
  return {};
}

// A program on PATH, if there is one.
std::optional<std::filesystem::path> on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream directories(path != nullptr ? path : "");
  for (std::string directory; std::getline(directories, directory, ':');) {
    const auto candidate = std::filesystem::path(directory) / program;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

// Why no kubectl here can build the manifests, or nothing. They need kubectl
// 1.26 or later: the README's clusters (1.27 on) take a client one minor
// version older; Debian 12's kubernetes-client, 1.20, has a kustomize that
// reads neither `patches` nor directories as resources.
std::optional<std::string> why_no_kustomize() {
  constexpr int kOldestMinor = 26;
  const auto kubectl = on_path("kubectl");
  if (!kubectl) return "kubectl is not installed";
  const auto version = ipp::testing::run_command({*kubectl, "version", "--client"});
  if (version.exit_code != 0) return "kubectl version --client failed: " + version.err;
  std::smatch minor;
  if (!std::regex_search(version.out, minor, std::regex(R"(v1\.(\d+))")) ||
      std::stoi(minor[1]) < kOldestMinor) {
    return "kubectl older than 1." + std::to_string(kOldestMinor) + ": " + version.out;
  }
  return std::nullopt;
}

// The objects `kubectl kustomize` builds from a directory; none where no
// kubectl can (why_no_kustomize), which the project does not need (the tests
// above read the files themselves).
std::optional<std::vector<YAML::Node>> kustomized(const std::filesystem::path& relative) {
  if (why_no_kustomize()) return std::nullopt;
  const auto built = ipp::testing::run_command(
      {*on_path("kubectl"), "kustomize", (kSource / relative).string()}, std::chrono::seconds(60));
  if (built.exit_code != 0) {
    throw std::runtime_error("kubectl kustomize " + relative.string() + " failed:\n" + built.err);
  }
  return YAML::LoadAll(built.out);
}

YAML::Node object_of_kind(const std::vector<YAML::Node>& objects, const std::string& kind) {
  for (const auto& object : objects) {
    if (object.IsMap() && object["kind"] && object["kind"].Scalar() == kind) return object;
  }
  throw std::runtime_error("kustomize built no " + kind);
}

// The files a projected volume of Secrets gives its mount.
std::set<std::string> projected_files(const YAML::Node& volume) {
  std::set<std::string> files;
  for (const auto& source : volume["projected"]["sources"]) {
    for (const auto& item : source["secret"]["items"]) files.insert(item["path"].as<std::string>());
  }
  return files;
}

// A container's mount of the pod's volume that has `source` (a configMap,
// a projected one), and that volume.
std::pair<YAML::Node, YAML::Node> mount_of(const YAML::Node& pod, const std::string& source) {
  const YAML::Node container = pod["containers"][0];
  for (const auto& volume : pod["volumes"]) {
    if (!volume[source]) continue;
    for (const auto& mount : container["volumeMounts"]) {
      if (mount["name"].as<std::string>() == volume["name"].as<std::string>()) {
        return {mount, volume};
      }
    }
  }
  throw std::runtime_error("the container mounts no " + source + " volume");
}

class DeploymentFiles : public ::testing::Test {
 protected:
  const ServerConfig settings = parse_server_config(text_of("deploy/kubernetes/server.yaml"));
  const int port = split_host_port(settings.listen).second;
  const YAML::Node kustomization = yaml_of("deploy/kubernetes/kustomization.yaml");
  const YAML::Node pod = yaml_of("deploy/kubernetes/deployment.yaml")["spec"]["template"]["spec"];
  const YAML::Node container = pod["containers"][0];
  const YAML::Node service = yaml_of("deploy/kubernetes/service.yaml")["spec"];
  const YAML::Node network_policy = yaml_of("deploy/kubernetes/network-policy.yaml");
  const YAML::Node compose = yaml_of("deploy/compose.yaml");
  // The time the server may take to stop after SIGTERM.
  const double shutdown_s = settings.drain_period_s + settings.shutdown_deadline_s;
};

// deploy/secured/: the same server asking for tokens and speaking TLS.
class SecuredOverlay : public DeploymentFiles {
 protected:
  const YAML::Node overlay = yaml_of("deploy/secured/kustomization.yaml");
  const YAML::Node patched_pod =
      yaml_of("deploy/secured/deployment-patch.yaml")["spec"]["template"]["spec"];
  const YAML::Node patched = patched_pod["containers"][0];
  const ServerConfig layered =
      parse_server_config(text_of("deploy/secured/security.yaml"), settings);
  const std::filesystem::path secrets = patched["volumeMounts"][0]["mountPath"].as<std::string>();
  // The files the Secrets give the mount.
  std::set<std::string> mounted_files() const { return projected_files(patched_pod["volumes"][0]); }
};

TEST_F(SecuredOverlay, LayersItsSettingsOverTheDeploymentsAndMountsTheFilesTheyName) {
  // The base beside the overlay: kustomize refuses a base directory that
  // holds the overlay.
  const auto overlay_dir = std::filesystem::canonical(kSource / "deploy/secured");
  const auto base =
      std::filesystem::weakly_canonical(overlay_dir / overlay["resources"][0].as<std::string>());
  EXPECT_EQ(base, std::filesystem::canonical(kSource / "deploy/kubernetes"));
  EXPECT_FALSE(overlay_dir.string().starts_with(base.string() + "/")) << base;
  const YAML::Node generated = overlay["configMapGenerator"][0];
  EXPECT_EQ(generated["name"].as<std::string>(),
            kustomization["configMapGenerator"][0]["name"].as<std::string>());
  EXPECT_EQ(generated["behavior"].as<std::string>(), "merge");
  // The server reads the deployment's settings, then the overlay's, from
  // the settings' mount.
  const YAML::Node args = patched["args"];
  ASSERT_EQ(args.size(), 4u);
  EXPECT_EQ(args[1].as<std::string>(), argument_after(container["args"], "--config"));
  const std::filesystem::path security = args[3].as<std::string>();
  EXPECT_EQ(security.parent_path().string(),
            container["volumeMounts"][0]["mountPath"].as<std::string>());
  EXPECT_EQ(security.filename().string(), generated["files"][0].as<std::string>());

  EXPECT_EQ(layered.listen, settings.listen);
  EXPECT_EQ(layered.limits.max_sessions, settings.limits.max_sessions);
  EXPECT_EQ(patched_pod["volumes"][0]["name"].as<std::string>(),
            patched["volumeMounts"][0]["name"].as<std::string>());
  // The token and key readable by the server's group only.
  EXPECT_EQ(patched_pod["securityContext"]["fsGroup"].as<int>(),
            pod["securityContext"]["runAsGroup"].as<int>());
  EXPECT_EQ(patched_pod["volumes"][0]["projected"]["defaultMode"].as<int>(), 0440);
  const auto files = mounted_files();
  for (const std::filesystem::path file :
       {layered.tokens_file, layered.tls_cert_file, layered.tls_key_file}) {
    EXPECT_EQ(file.parent_path(), secrets) << file;
    EXPECT_TRUE(files.contains(file.filename().string())) << file;
  }
}

TEST_F(SecuredOverlay, ProbesOverTlsTheServiceByTheNameItsCertificateCarries) {
  const std::string service_name =
      yaml_of("deploy/kubernetes/service.yaml")["metadata"]["name"].as<std::string>();
  for (const char* kind : {"readinessProbe", "livenessProbe"}) {
    const YAML::Node probe = patched[kind];
    // Null removes the base's gRPC probe, which speaks no TLS.
    ASSERT_TRUE(probe["grpc"].IsDefined()) << kind;
    EXPECT_TRUE(probe["grpc"].IsNull()) << kind;
    const YAML::Node command = probe["exec"]["command"];
    EXPECT_EQ(command[0].as<std::string>(), "ipp") << kind;
    EXPECT_EQ(split_host_port(argument_after(command, "--server")).second, port) << kind;
    const std::filesystem::path authority = argument_after(command, "--tls-ca");
    EXPECT_EQ(authority.parent_path(), secrets) << kind;
    EXPECT_TRUE(mounted_files().contains(authority.filename().string())) << kind;
    EXPECT_EQ(argument_after(command, "--tls-server-name"), service_name) << kind;
    // The CLI gives up before Kubernetes does.
    EXPECT_LT(std::stod(argument_after(command, "--timeout-s")),
              container[kind]["timeoutSeconds"].as<double>())
        << kind;
  }
  EXPECT_EQ(argument_after(patched["readinessProbe"]["exec"]["command"], "--service"),
            container["readinessProbe"]["grpc"]["service"].as<std::string>());
}

TEST_F(SecuredOverlay, TellsTheServiceNoLongerToSpeakHttp2InTheClear) {
  const YAML::Node base = yaml_of("deploy/kubernetes/service.yaml");
  ASSERT_EQ(base["spec"]["ports"][0]["appProtocol"].as<std::string>(), "kubernetes.io/h2c");
  bool patched_service = false;
  for (const auto& patch : overlay["patches"]) {
    const YAML::Node service = yaml_of("deploy/secured/" + patch["path"].as<std::string>());
    if (service["kind"].as<std::string>() != "Service") continue;
    patched_service = true;
    EXPECT_EQ(service["metadata"]["name"].as<std::string>(),
              base["metadata"]["name"].as<std::string>());
    // Ports merge by their port number.
    const YAML::Node port_patch = service["spec"]["ports"][0];
    EXPECT_EQ(port_patch["port"].as<int>(), base["spec"]["ports"][0]["port"].as<int>());
    ASSERT_TRUE(port_patch["appProtocol"].IsDefined());
    EXPECT_TRUE(port_patch["appProtocol"].IsNull());
  }
  EXPECT_TRUE(patched_service);
}

TEST_F(SecuredOverlay, TheLimitsAgreeAloneAndLayered) {
  EXPECT_NO_THROW(check_limits_agree(settings.limits));
  EXPECT_NO_THROW(check_limits_agree(layered.limits));
}

TEST_F(DeploymentFiles, TheSettingsListenBeyondTheContainer) {
  EXPECT_EQ(split_host_port(settings.listen).first, "0.0.0.0");
  EXPECT_EQ(from_dockerfile(R"(EXPOSE (\d+))"), std::to_string(port));
  EXPECT_EQ(from_dockerfile(R"re("--listen", "0\.0\.0\.0:(\d+)")re"), std::to_string(port));
  EXPECT_EQ(from_dockerfile(R"re(HEALTHCHECK[^[]*\[.*"127\.0\.0\.1:(\d+)")re"),
            std::to_string(port));
}

TEST_F(DeploymentFiles, KubernetesProbesAndServesThePortTheSettingsListenOn) {
  EXPECT_EQ(container["ports"][0]["containerPort"].as<int>(), port);
  EXPECT_EQ(container["readinessProbe"]["grpc"]["port"].as<int>(), port);
  EXPECT_EQ(container["readinessProbe"]["grpc"]["service"].as<std::string>(),
            "ipp.v1.PlannerService");
  EXPECT_EQ(container["livenessProbe"]["grpc"]["port"].as<int>(), port);
  EXPECT_EQ(service["ports"][0]["port"].as<int>(), port);
  EXPECT_EQ(service["ports"][0]["targetPort"].as<std::string>(),
            container["ports"][0]["name"].as<std::string>());
}

TEST_F(DeploymentFiles, KubernetesLetsInCallsOnTheServedPortAloneAndLetsNothingOut) {
  const YAML::Node policy = network_policy["spec"];
  const YAML::Node pod_labels =
      yaml_of("deploy/kubernetes/deployment.yaml")["spec"]["template"]["metadata"]["labels"];
  const YAML::Node selected = policy["podSelector"]["matchLabels"];
  ASSERT_TRUE(selected.IsMap() && selected.size() > 0) << "an empty selector takes every pod";
  for (const auto& label : selected) {
    EXPECT_EQ(pod_labels[label.first.Scalar()].as<std::string>(), label.second.Scalar())
        << label.first.Scalar();
  }
  std::set<std::string> types;
  for (const auto& type : policy["policyTypes"]) types.insert(type.as<std::string>());
  EXPECT_EQ(types, (std::set<std::string>{"Ingress", "Egress"}));
  ASSERT_EQ(policy["ingress"].size(), 1u);
  const YAML::Node rule = policy["ingress"][0];
  EXPECT_FALSE(rule["from"].IsDefined()) << "clients come from wherever the Service reaches";
  ASSERT_EQ(rule["ports"].size(), 1u);
  EXPECT_EQ(rule["ports"][0]["port"].as<std::string>(),
            container["ports"][0]["name"].as<std::string>());
  EXPECT_EQ(rule["ports"][0]["protocol"].as<std::string>(), "TCP");
  ASSERT_TRUE(policy["egress"].IsSequence());
  EXPECT_EQ(policy["egress"].size(), 0u);
  bool listed = false;
  for (const auto& resource : kustomization["resources"]) {
    listed = listed || resource.as<std::string>() == "network-policy.yaml";
  }
  EXPECT_TRUE(listed);
}

TEST_F(DeploymentFiles, KubernetesMountsTheGeneratedSettingsWhereTheServerReadsThem) {
  const std::filesystem::path config = argument_after(container["args"], "--config");
  const YAML::Node generated = kustomization["configMapGenerator"][0];
  ASSERT_EQ(container["volumeMounts"].size(), 1u);
  EXPECT_EQ(container["volumeMounts"][0]["mountPath"].as<std::string>(),
            config.parent_path().string());
  EXPECT_EQ(pod["volumes"][0]["name"].as<std::string>(),
            container["volumeMounts"][0]["name"].as<std::string>());
  EXPECT_EQ(pod["volumes"][0]["configMap"]["name"].as<std::string>(),
            generated["name"].as<std::string>());
  EXPECT_EQ(generated["files"][0].as<std::string>(), config.filename().string());
  for (const auto& resource : kustomization["resources"]) {
    EXPECT_TRUE(
        std::filesystem::exists(kSource / "deploy/kubernetes" / resource.as<std::string>()));
  }
}

TEST_F(DeploymentFiles, ShutdownFitsTheGracePeriods) {
  EXPECT_GT(pod["terminationGracePeriodSeconds"].as<double>(), shutdown_s);
  const std::string compose_grace = compose["services"]["server"]["stop_grace_period"].Scalar();
  ASSERT_EQ(compose_grace.back(), 's');
  EXPECT_GT(std::stod(compose_grace), shutdown_s);
}

TEST_F(DeploymentFiles, ComposeRunsTheServerOnTheSettingsAndTheMissionAgainstIt) {
  const YAML::Node server = compose["services"]["server"];
  // Published on the host's loopback alone: the server asks for no tokens.
  EXPECT_EQ(server["ports"][0].as<std::string>(),
            "127.0.0.1:" + std::to_string(port) + ":" + std::to_string(port));
  const YAML::Node settings_config = server["configs"][0];
  EXPECT_EQ(argument_after(server["command"], "--config"),
            settings_config["target"].as<std::string>());
  const YAML::Node file = compose["configs"][settings_config["source"].as<std::string>()]["file"];
  EXPECT_TRUE(std::filesystem::equivalent(kSource / "deploy" / file.as<std::string>(),
                                          kSource / "deploy/kubernetes/server.yaml"));

  const YAML::Node mission = compose["services"]["mission"]["command"];
  EXPECT_EQ(argument_after(mission, "--server"), "server:" + std::to_string(port));
  const std::filesystem::path installed = argument_after(mission, "run");
  EXPECT_EQ(installed.parent_path(), "/opt/ipp/share/ipp/missions");
  EXPECT_TRUE(std::filesystem::exists(kSource / "missions" / installed.filename()));
  // Results outside the volume would go with the container.
  const std::string volume = compose["services"]["mission"]["volumes"][0].as<std::string>();
  const std::string results = volume.substr(volume.find(':') + 1) + "/";
  EXPECT_EQ(argument_after(mission, "--out").rfind(results, 0), 0u) << results;
}

TEST_F(DeploymentFiles, TheImageRunsAsTheManifestsUserUnderTheProjectVersion) {
  const std::string uid = from_dockerfile(R"(useradd .*--uid (\d+))");
  EXPECT_EQ(from_dockerfile(R"(useradd .*--gid (\d+))"), uid);
  EXPECT_EQ(from_dockerfile(R"(\nUSER (\S+))"), uid);
  EXPECT_EQ(pod["securityContext"]["runAsUser"].as<std::string>(), uid);
  EXPECT_EQ(pod["securityContext"]["runAsGroup"].as<std::string>(), uid);
  EXPECT_EQ(compose["services"]["mission"]["user"].as<std::string>(),
            "${IPP_UID:-" + uid + "}:${IPP_GID:-" + uid + "}");
  EXPECT_EQ(from_dockerfile(R"(-t ipp:(\S+) \.)"), IPP_VERSION);
  EXPECT_EQ(kustomization["images"][0]["name"].as<std::string>(),
            container["image"].as<std::string>());
  EXPECT_EQ(kustomization["images"][0]["newTag"].as<std::string>(), IPP_VERSION);
  for (const char* name : {"server", "mission"}) {
    EXPECT_EQ(compose["services"][name]["image"].as<std::string>(),
              std::string("ipp:") + IPP_VERSION);
  }
}

// A shipped mission that flies: its keys load, and the server takes its
// planner and map settings as they are.
TEST(ShippedMissions, LoadAndTheirSettingsAreOnesTheServerAccepts) {
  std::size_t missions = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSource / "missions")) {
    if (entry.path().extension() != ".yaml") continue;
    ++missions;
    const auto spec = ipp::client::load_mission(entry.path().string());
    EXPECT_NO_THROW(resolve_session_config(spec.planner, spec.config_yaml, {})) << entry.path();
    EXPECT_TRUE(std::filesystem::exists(spec.scene_path)) << entry.path();
  }
  EXPECT_GE(missions, 2u);
}

// What a cluster is given: each directory built by kustomize, the pod
// mounting the settings' generated ConfigMap by its hashed name.
class Kustomized : public DeploymentFiles {
 protected:
  struct Build {
    YAML::Node settings;  // the ConfigMap's files
    std::filesystem::path settings_mount;
    YAML::Node pod;
    YAML::Node container;
    YAML::Node service_port;
  };
  std::optional<Build> build(const std::filesystem::path& relative) const {
    const auto objects = kustomized(relative);
    if (!objects) return std::nullopt;
    const YAML::Node config_map = object_of_kind(*objects, "ConfigMap");
    const YAML::Node pod = object_of_kind(*objects, "Deployment")["spec"]["template"]["spec"];
    const auto [mount, volume] = mount_of(pod, "configMap");
    const std::string name = config_map["metadata"]["name"].as<std::string>();
    EXPECT_EQ(volume["configMap"]["name"].as<std::string>(), name);
    // Hashed, so that changed settings replace the pod.
    const std::string generated = kustomization["configMapGenerator"][0]["name"].as<std::string>();
    EXPECT_TRUE(name.starts_with(generated + "-")) << name;
    return Build{config_map["data"], mount["mountPath"].as<std::string>(), pod,
                 pod["containers"][0], object_of_kind(*objects, "Service")["spec"]["ports"][0]};
  }
};

TEST_F(Kustomized, TheDeploymentReadsTheSettingsFileFromItsConfigMap) {
  const auto built = build("deploy/kubernetes");
  if (!built) GTEST_SKIP() << *why_no_kustomize();
  EXPECT_EQ(built->settings["server.yaml"].as<std::string>(),
            text_of("deploy/kubernetes/server.yaml"));
  EXPECT_EQ(argument_after(built->container["args"], "--config"),
            built->settings_mount / "server.yaml");
  EXPECT_EQ(built->container["image"].as<std::string>(), std::string("ipp:") + IPP_VERSION);
  EXPECT_EQ(built->container["readinessProbe"]["grpc"]["port"].as<int>(), port);
  EXPECT_EQ(built->service_port["appProtocol"].as<std::string>(), "kubernetes.io/h2c");
}

TEST_F(Kustomized, TheSecuredOverlayLayersItsSettingsAndProbesOverTls) {
  const auto built = build("deploy/secured");
  if (!built) GTEST_SKIP() << *why_no_kustomize();
  EXPECT_EQ(built->settings["server.yaml"].as<std::string>(),
            text_of("deploy/kubernetes/server.yaml"));
  EXPECT_EQ(built->settings["security.yaml"].as<std::string>(),
            text_of("deploy/secured/security.yaml"));
  // The base's settings, then the overlay's, as the server will layer them.
  const YAML::Node args = built->container["args"];
  ASSERT_EQ(args.size(), 4u);
  EXPECT_EQ(args[1].as<std::string>(), built->settings_mount / "server.yaml");
  EXPECT_EQ(args[3].as<std::string>(), built->settings_mount / "security.yaml");
  const ServerConfig layered =
      parse_server_config(built->settings["security.yaml"].as<std::string>(),
                          parse_server_config(built->settings["server.yaml"].as<std::string>()));
  // The files the settings name, in the Secrets' mount.
  const auto [secrets_mount, secrets] = mount_of(built->pod, "projected");
  std::set<std::string> mounted;
  for (const auto& file : projected_files(secrets)) {
    mounted.insert(secrets_mount["mountPath"].as<std::string>() + "/" + file);
  }
  for (const std::string& file :
       {layered.tokens_file, layered.tls_cert_file, layered.tls_key_file}) {
    EXPECT_TRUE(mounted.contains(file)) << file;
  }
  EXPECT_FALSE(built->service_port["appProtocol"].IsDefined()) << "TLS is not h2c";
  EXPECT_EQ(built->service_port["port"].as<int>(), port);
  // The base's gRPC probes, which speak no TLS, are gone.
  for (const char* kind : {"readinessProbe", "livenessProbe"}) {
    const YAML::Node probe = built->container[kind];
    EXPECT_FALSE(probe["grpc"].IsDefined()) << kind;
    EXPECT_TRUE(mounted.contains(argument_after(probe["exec"]["command"], "--tls-ca"))) << kind;
  }
}

}  // namespace
}  // namespace ipp::service
