# Read by ipp-server over ../kubernetes/server.yaml (see kustomization.yaml): the
# tokens and the certificate, from the two Secrets deployment-patch.yaml
# mounts. The server reads the certificate and key again every
# reload_interval_s, so a renewal (cert-manager's, say) is served without a
# restart; tokens are read again on SIGHUP, once the changed Secret has
# reached the pod (a minute or two):
#   kubectl exec deploy/ipp-server -- sh -c 'kill -HUP 1'
auth:
  tokens_file: /etc/ipp-secrets/tokens
tls:
  cert_file: /etc/ipp-secrets/tls.crt
  key_file: /etc/ipp-secrets/tls.key
  # Mutual TLS: clients (ipp --tls-cert FILE --tls-key FILE) need a
  # certificate one of these authorities signed. Without auth.tokens_file, a
  # certificate's common name names its client. To turn it on, all three:
  # uncomment the line below; add clients.crt (and a probe.crt, probe.key
  # signed by it) to the ipp-server-tls Secret and to the items
  # deployment-patch.yaml mounts; give both probes there
  # --tls-cert /etc/ipp-secrets/probe.crt --tls-key /etc/ipp-secrets/probe.key
  # (without, every probe's handshake fails and the pod is restarted).
  # client_ca_file: /etc/ipp-secrets/clients.crt
  reload_interval_s: 60
