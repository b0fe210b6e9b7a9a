apiVersion: apps/v1
kind: Deployment
metadata:
  name: ipp-server
  labels:
    app.kubernetes.io/name: ipp-server
spec:
  # Sessions live in the server's memory. One replica, replaced rather than
  # rolled, so that a vehicle's session is never split between two servers;
  # run one Deployment per fleet to plan for more vehicles.
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app.kubernetes.io/name: ipp-server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ipp-server
      annotations:
        # Its sessions go with the pod: the cluster autoscaler is not to
        # evict it to shrink the cluster (a drain still does; see README).
        cluster-autoscaler.kubernetes.io/safe-to-evict: "false"
    spec:
      # Longer than server.yaml's drain_period_s and shutdown_deadline_s.
      terminationGracePeriodSeconds: 30
      # The server never calls the Kubernetes API.
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: ipp-server
          image: ipp
          command: ["ipp-server"]
          args: ["--config", "/etc/ipp/server.yaml"]
          ports:
            - name: grpc
              containerPort: 50051
          # The server's grpc.health.v1 service: NOT_SERVING while draining.
          readinessProbe:
            grpc:
              port: 50051
              service: ipp.v1.PlannerService
            periodSeconds: 5
            timeoutSeconds: 5
          # Planning keeps the cores busy: a slow answer is not a dead server.
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 6
          resources:
            # The planner's worker threads use every core they are given;
            # one is enough to plan in real time. No CPU limit: the request
            # already guarantees the other pods of the node their share
            # whenever they want it, and a limit would only throttle planning
            # (and the answers of NextTrajectory) when the node is idle; set
            # one where a namespace's quota demands it.
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              memory: 6Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: config
              mountPath: /etc/ipp
              readOnly: true
      volumes:
        - name: config
          configMap:
            name: ipp-server-config
