# ipp-server on Kubernetes (1.27 or later, for gRPC probes):
#   kubectl apply -k deploy/kubernetes/
# (deploy/secured/ builds on this one.) The image must be where the cluster can pull it: push it and set its name
# here with `kustomize edit set image ipp=REGISTRY/ipp:0.1.0`.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - deployment.yaml
  - service.yaml
  - network-policy.yaml
# The settings' hash goes into the ConfigMap's name, so that changing them
# replaces the pod.
configMapGenerator:
  - name: ipp-server-config
    files:
      - server.yaml
images:
  - name: ipp
    newTag: 0.1.0
