# A grasp dataset as a Kubernetes Indexed Job: one pod per shard. JOB_COMPLETION_INDEX is the
# shard's index; the pod's environment does not carry the count, so it is given with
# --shard-count (keep it equal to `completions`). A failed pod is retried (backoffLimitPerIndex)
# with the same command: a written shard is skipped, a killed one left no partial file.
#
#   kubectl apply -f scripts/k8s-batch-job.yaml
#
# The image is any image with the baxter-grasp binary; /data is a volume holding the objects
# (manifest.jsonl and its meshes) and receiving the shard files.
apiVersion: batch/v1
kind: Job
metadata:
  name: baxter-grasp-batch
spec:
  completionMode: Indexed
  completions: 100
  parallelism: 20
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: batch
          image: baxter-grasp:latest
          command: ["baxter-grasp", "batch",
                    "--manifest", "/data/objects/manifest.jsonl",
                    "--out", "/data/dataset",
                    "--shard-count", "100",
                    "--quiet"]
          env:
            - name: RAYON_NUM_THREADS
              value: "2"
          resources:
            requests: {cpu: "2", memory: 512Mi}
            limits: {cpu: "2", memory: 1Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: baxter-grasp-data}
