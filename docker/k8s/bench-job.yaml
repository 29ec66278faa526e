# The Monte Carlo study of docs/study.md (`make bench`: base scenario, unisat vs multiobjective,
# 100 runs, seed 1) as 8 Kubernetes pods, then one merge: `unisat bench --shard i/8` keeps the
# runs r with r % 8 == i, and `unisat bench merge` joins the shards into the very result one
# process gives (tests/docker/test_bench_job.sh runs these commands without Kubernetes and checks it).
#
# Needs the image (docker/Dockerfile) where the nodes can pull it: push it to your registry
# and change `image:` below (or `kind load docker-image unisat:0.1.0`), and a storage class
# that offers ReadWriteMany (NFS, CephFS, EFS, Azure Files...) for the results volume.
#
#   # 1. the volume and the 8 shards
#   kubectl apply -f docker/k8s/bench-job.yaml -l unisat.io/step=shards
#   kubectl wait --for=condition=complete job/bench --timeout=2h
#   # 2. the merge, once every shard has completed (a Job cannot wait for another Job)
#   kubectl apply -f docker/k8s/bench-job.yaml -l unisat.io/step=merge
#   kubectl wait --for=condition=complete job/bench-merge --timeout=10m
#   kubectl logs job/bench-merge      # the table of mean final OSPA(2) with its 95% margin
#   # 3. the files (study.json, study.svg, shard-*.json) are on the volume: copy them out
#   #    through a pod that mounts it (kubectl cp uses the image's tar)
#   kubectl run bench-results --image=unisat:0.1.0 --restart=Never --overrides='{"spec": {
#     "volumes": [{"name": "r", "persistentVolumeClaim": {"claimName": "unisat-bench-results"}}],
#     "containers": [{"name": "bench-results", "image": "unisat:0.1.0", "command": ["sleep", "3600"],
#                     "volumeMounts": [{"name": "r", "mountPath": "/results"}]}]}}'
#   kubectl wait --for=condition=ready pod/bench-results
#   kubectl cp bench-results:/results/study.json study.json
#   kubectl cp bench-results:/results/study.svg study.svg
#   kubectl delete pod bench-results
#
# Jobs are immutable: to run the study again, `kubectl delete job bench bench-merge` first
# (the volume and its files stay; `kubectl delete pvc unisat-bench-results` removes them).
# A failed shard pod is retried with the same index (backoffLimit); the merge refuses a run
# that is in two shards and checks that every shard has the same configuration.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: unisat-bench-results
  labels:
    app.kubernetes.io/name: unisat
    unisat.io/step: shards
spec:
  accessModes: ["ReadWriteMany"]
  # storageClassName: nfs-client   # one that supports ReadWriteMany
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: bench
  labels:
    app.kubernetes.io/name: unisat
    unisat.io/step: shards
spec:
  completionMode: Indexed
  completions: 8   # = n of --shard i/n below
  parallelism: 8
  backoffLimit: 8
  template:
    metadata:
      labels:
        app.kubernetes.io/name: unisat
        unisat.io/step: shards
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001   # the results volume is writable by the image's user `unisat`
      containers:
        - name: bench
          image: unisat:0.1.0
          imagePullPolicy: IfNotPresent
          # The image's ENTRYPOINT is /opt/unisat/bin/unisat. The Job controller sets
          # JOB_COMPLETION_INDEX (0..7) in the container's environment, and Kubernetes expands
          # $(JOB_COMPLETION_INDEX) in args itself: no shell needed. --jobs matches the CPUs
          # asked for (the default, every core of the node, would be throttled by the limit).
          args:
            - bench
            - --scenario
            - base
            - --planners
            - unisat,multiobjective
            - --runs
            - "100"
            - --seed
            - "1"
            - --jobs
            - "2"
            - --shard
            - $(JOB_COMPLETION_INDEX)/8
            - --out
            - /results/shard-$(JOB_COMPLETION_INDEX).json
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: unisat-bench-results
---
apiVersion: batch/v1
kind: Job
metadata:
  name: bench-merge
  labels:
    app.kubernetes.io/name: unisat
    unisat.io/step: merge
spec:
  completions: 1
  backoffLimit: 2
  template:
    metadata:
      labels:
        app.kubernetes.io/name: unisat
        unisat.io/step: merge
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: merge
          image: unisat:0.1.0
          imagePullPolicy: IfNotPresent
          # `bench merge` takes the shard files as arguments (it does not glob): the shell
          # expands shard-*.json, and refuses to merge unless there are exactly the 8 shards
          # (a missing one would only make the study smaller; a stale one from another study
          # is refused by the merge itself, its configuration differing).
          command:
            - /bin/sh
            - -c
            - |
              set -eu
              set -- /results/shard-*.json
              if [ "$#" -ne 8 ] || [ ! -e "$1" ]; then
                echo "bench-merge: expected the 8 shards /results/shard-0..7.json, found: $*" >&2
                exit 1
              fi
              exec /opt/unisat/bin/unisat bench merge "$@" --out /results/study.json --svg /results/study.svg
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: unisat-bench-results
