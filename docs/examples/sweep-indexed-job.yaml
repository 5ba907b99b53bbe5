# A boxfish sweep on Kubernetes: 4 shards as one Indexed Job, the shards'
# CSVs on a shared volume, then a merge Job. See docs/sweeps.md.
#
#   kubectl apply -f sweep-indexed-job.yaml -l step=sweep
#   kubectl wait --for=condition=complete --timeout=2h job/boxfish-sweep
#   kubectl apply -f sweep-indexed-job.yaml -l step=merge
#   kubectl wait --for=condition=complete --timeout=10m job/boxfish-sweep-merge
#
# (`-l` applies only the objects of this file with that label, so the merge
# Job is created after every shard has finished.)
#
# The image: `boxfish:latest` is a placeholder for an image you build from
# this repository, with the `boxfish` binary (`cargo build --release -p
# boxfish`, target/release/boxfish) on its PATH; push it to a registry your
# cluster pulls from and put its name in both Jobs.
---
# Where the shards and the merged CSV live. ReadWriteMany, because the
# shards' pods may run on different nodes at once; with a ReadWriteOnce
# class, pin the pods to one node (or set parallelism to 1).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: boxfish-sweep-data
  labels:
    app: boxfish-sweep
    step: sweep
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: boxfish-sweep
  labels:
    app: boxfish-sweep
    step: sweep
spec:
  completionMode: Indexed
  # One pod per shard; JOB_COMPLETION_INDEX runs 0..completions-1, so the
  # shard is index + 1. SHARDS below must equal completions.
  completions: 4
  parallelism: 4
  # A failed pod is started again with the same index; the sweep resumes
  # its shard from the rows already on the volume.
  backoffLimit: 8
  template:
    metadata:
      labels:
        app: boxfish-sweep
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: boxfish:latest  # placeholder: built from this repository
          imagePullPolicy: IfNotPresent
          env:
            - name: SHARDS
              value: "4"
          workingDir: /data
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              i=$((JOB_COMPLETION_INDEX + 1))
              mkdir -p shards
              echo "shard $i/$SHARDS"
              exec boxfish sweep forward \
                --grid f=0.5:3:0.5 --grid K_T=10,20,30 --duration 60 \
                --shard "$i/$SHARDS" \
                --out "shards/shard-$i.csv" \
                --jobs 1
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: boxfish-sweep-data
---
apiVersion: batch/v1
kind: Job
metadata:
  name: boxfish-sweep-merge
  labels:
    app: boxfish-sweep
    step: merge
spec:
  # A refusal (a missing shard or row, a torn line) is not cured by
  # retrying: fix the shard, delete this Job and apply it again.
  backoffLimit: 0
  template:
    metadata:
      labels:
        app: boxfish-sweep-merge
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: boxfish:latest  # placeholder: built from this repository
          imagePullPolicy: IfNotPresent
          env:
            - name: SHARDS
              value: "4"
          workingDir: /data
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              shards=""
              i=1
              while [ "$i" -le "$SHARDS" ]; do
                shards="$shards shards/shard-$i.csv"
                i=$((i + 1))
              done
              # $shards is split into words on purpose.
              boxfish sweep merge $shards --out sweep.csv
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: boxfish-sweep-data
