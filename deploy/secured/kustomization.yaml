# ipp-server asking for bearer tokens and speaking TLS, on top of
# ../kubernetes/:
#   kubectl create secret generic ipp-server-tokens --from-file=tokens=TOKENS_FILE
#   kubectl create secret generic ipp-server-tls --from-file=tls.crt=CERT \
#     --from-file=tls.key=KEY --from-file=ca.crt=CA   # or cert-manager's, from a private CA
#   kubectl apply -k deploy/secured/
# The certificate must name the Service, ipp-server (the probes check that
# name), besides the names clients dial.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../kubernetes
# security.yaml beside server.yaml in the settings' ConfigMap; the server
# reads it over server.yaml.
configMapGenerator:
  - name: ipp-server-config
    behavior: merge
    files:
      - security.yaml
patches:
  - path: deployment-patch.yaml
  - path: service-patch.yaml
